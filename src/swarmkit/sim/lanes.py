"""The lanes engine's Python side: which engine a batch uses, how its runs are grouped into lanes, and the
compiler flag its inner loops need.

Why groups of one swarm size: a lane loop runs over the robots of L runs at once, so runs of different
sizes would pad the smaller ones (measured 1.4-1.7x slower at U{10..19} robots: issue 35). Runs are sorted
by swarm size and each size is cut into groups of at most :data:`LANES_MAX` runs; a group's lanes are its
runs in index order. A run's result does not depend on its group (:mod:`swarmkit.sim.loop_lanes`).

Why the numba version is pinned for this engine: the lane loops vectorise only when LLVM knows that the
arrays do not alias. numba has that flag (``Flags.noalias``, which marks a function's pointer arguments
``noalias``) but no decorator option for it; this module maps one (``_noalias``) onto its CPU target
options. That reaches into numba's internals, so it is done only for the versions in
:data:`TESTED_NUMBA`, where tests/test_lanes.py checks that the lane loops compile to vector code. With
any other numba the lanes engine is not used: the batch warns once and runs the scalar engine.
"""

from __future__ import annotations

import os
import warnings
from typing import Any

import numba
import numpy as np

from swarmkit.errors import SwarmkitError

#: numba versions (major.minor) whose CPU target options the ``_noalias`` mapping is tested with.
TESTED_NUMBA = ("0.68",)
#: The most runs stepped together (measured: benchmarks/bench_sim.py --lanes).
LANES_MAX = 64
#: The engines a batch can use; ``SWARMKIT_ENGINE`` chooses (unset: scalar).
ENGINES = ("scalar", "lanes")
ENGINE_ENV = "SWARMKIT_ENGINE"


def numba_tested() -> bool:
    """Whether this numba is one the ``_noalias`` mapping is tested with."""
    return ".".join(numba.__version__.split(".")[:2]) in TESTED_NUMBA


def _register_noalias() -> dict[str, Any]:
    """The decorator options of the lane loops: ``_noalias`` where this numba is tested, else none."""
    if not numba_tested():
        return {}
    from numba.core.cpu import CPUTargetOptions
    from numba.core.options import TargetOptions

    if not hasattr(CPUTargetOptions, "_noalias"):
        CPUTargetOptions._noalias = TargetOptions.Mapping("noalias")  # type: ignore[attr-defined]
    return {"_noalias": True}


#: What :mod:`swarmkit.sim.loop_lanes` adds to its inner loops' ``numba.njit`` options.
CORE_OPTIONS = _register_noalias()

_WARNED: set[str] = set()


def engine_name(requested: str | None = None) -> str:
    """The engine a batch runs: ``requested``, else ``$SWARMKIT_ENGINE``, else ``scalar``; ``lanes`` on a
    numba it is not tested with gives ``scalar`` and one warning per process (module docstring)."""
    name = requested if requested is not None else os.environ.get(ENGINE_ENV) or "scalar"
    if name not in ENGINES:
        where = f"${ENGINE_ENV}" if requested is None else "engine"
        raise SwarmkitError(f"{where}={name!r}: expected one of {', '.join(ENGINES)}")
    if name == "lanes" and not numba_tested():
        if "numba" not in _WARNED:
            _WARNED.add("numba")
            warnings.warn(
                f"the lanes engine is tested with numba {', '.join(TESTED_NUMBA)}, not {numba.__version__}: "
                "its loops may not vectorise, so the scalar engine runs instead",
                RuntimeWarning,
                stacklevel=3,
            )
        return "scalar"
    return name


def groups(n_robots: np.ndarray, lanes_max: int | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The batch's runs as groups of one swarm size: (run indices in group order, each group's start in
    them (one more entry than groups), each group's swarm size). Larger swarms first, so the threads'
    dynamic schedule ends with the cheap groups; each size is cut into near-equal groups of at most
    ``lanes_max`` runs (default :data:`LANES_MAX`, read when called)."""
    lanes_max = LANES_MAX if lanes_max is None else int(lanes_max)
    n = np.asarray(n_robots, np.int64)
    runs: list[np.ndarray] = []
    sizes: list[int] = []
    for size in sorted(set(n.tolist()), reverse=True):
        members = np.flatnonzero(n == size)
        k = -(-len(members) // lanes_max)
        runs.extend(np.array_split(members, k))
        sizes.extend([size] * k)
    start = np.zeros(len(runs) + 1, np.int64)
    start[1:] = np.cumsum([len(g) for g in runs])
    order = np.concatenate(runs).astype(np.int64) if runs else np.zeros(0, np.int64)
    return order, start, np.array(sizes, np.int64)
