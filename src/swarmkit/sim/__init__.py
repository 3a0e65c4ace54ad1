"""The simulator: compiled, batched, deterministic (docs/architecture.md "Engine"; docs/fidelity.md S1-S28).

Two engines run the same controller code (a case's controller composed with the step loop,
:mod:`swarmkit.sim.loop`, by :mod:`swarmkit.sim.compose`):

- ``numba`` (:mod:`swarmkit.sim.engine`): the original's world, point robots, lattice repulsion and the
  wall kill, many runs in lock-step in one compiled call;
- ``pymunk`` (:mod:`swarmkit.sim.rigid`): rigid discs and static wall segments, contacts solved by pymunk,
  one run per process at a time.

:func:`simulate` takes the same RunSpecs and returns the same BatchResult for either.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

#: The simulation engines, by name (``swarmkit simulate --engine``).
ENGINES = ("numba", "pymunk")


def check_engine(engine: str) -> str:
    """``engine`` if it names an engine, else a SwarmkitError naming the choices."""
    if engine not in ENGINES:
        from swarmkit.errors import SwarmkitError

        raise SwarmkitError(f"engine {engine!r}: expected one of {', '.join(ENGINES)}")
    return engine


def simulate(
    case: Any,
    runs: Sequence[Any],
    duration: float,
    *,
    engine: str = "numba",
    log: bool = True,
    processes: int | None = None,
) -> Any:
    """Simulate runs (RunSpecs) of a case with an engine; a :class:`swarmkit.sim.engine.BatchResult`.

    ``processes`` is the pymunk engine's number of worker processes (None: one per CPU); the numba engine
    uses numba's threads instead (``numba.set_num_threads``) and ignores it.
    """
    check_engine(engine)
    if engine == "pymunk":
        from swarmkit.sim import rigid

        return rigid.simulate(case, runs, duration, log=log, processes=processes)
    from swarmkit.sim import engine as numba_engine

    return numba_engine.simulate(case, runs, duration, log=log)
