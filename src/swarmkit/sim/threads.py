"""numba's worker threads for the engine's ``prange`` loops: one place that checks and applies a thread count.

The engine's results never depend on the thread count (see :mod:`swarmkit.sim.engine`), so this only
changes speed. A count above numba's pool size is clamped to it.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

from swarmkit.errors import SwarmkitError


def _checked(n: int) -> int:
    import numba

    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise SwarmkitError(f"--threads must be an integer >= 1, got {n!r}")
    return min(n, numba.config.NUMBA_NUM_THREADS)


def set_threads(n: int | None) -> None:
    """Use ``n`` numba threads from now on (None: leave numba's default)."""
    if n is None:
        return
    import numba

    numba.set_num_threads(_checked(n))


@contextlib.contextmanager
def limit_threads(n: int | None) -> Iterator[None]:
    """Use ``n`` numba threads inside the block, then restore the previous count (None: no change)."""
    if n is None:
        yield
        return
    import numba

    before = numba.get_num_threads()
    numba.set_num_threads(_checked(n))
    try:
        yield
    finally:
        numba.set_num_threads(before)
