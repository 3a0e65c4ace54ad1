"""One compiled kernel per (controller, fitness): the step loop with a case's parts inlined.

Why a module per pair rather than one kernel that switches on a controller code: the loop inlines a
controller's functions (a real call per robot and step costs more than the physics), so each controller
needs its own compiled loop, and numba caches compiled code per *source file*. :func:`kernel` therefore
copies the loop's source (:mod:`swarmkit.sim.loop`, unchanged) to a file of its own, whose name holds a hash
of every source the compiled code depends on (the loop, the engine's building blocks, the modules of the
controller's and fitness's functions, numba's version): an edit to any of them gives a new file and a fresh
compile, never a stale cache. The copy binds its parts by looking up its own module name here
(:func:`parts_for`), so it imports nothing of the user's by name and works for a case module loaded from a
file path.

Where the copies live: ``$SWARMKIT_KERNEL_DIR``, else ``$NUMBA_CACHE_DIR/swarmkit-kernels`` when numba's cache
is redirected, else ``~/.cache/swarmkit/kernels`` (``$XDG_CACHE_HOME``). Writes are atomic, so processes
that compose the same kernel at once agree.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib.util
import inspect
import os
import re
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

from swarmkit.atomic import atomic_write_text
from swarmkit.sim.controller import Controller, Fitness


@dataclass(frozen=True)
class Parts:
    """What one copy of the loop binds: the compiled parts and the compile-time constants."""

    init: Any
    control: Any
    pair: Any
    begin_step: Any
    end_step: Any
    fitness: Any
    oriented: bool
    n_acc: int
    item_radius: int
    #: The profiling copy (:func:`swarmkit.sim.loop.profile_batch` times each phase); False in the engines.
    profile: bool = False


#: The loop module itself (imported by tools that walk the package) binds no controller.
_UNBOUND = Parts(None, None, None, None, None, None, False, 0, -1, False)
_BOUND: dict[str, Parts] = {}
_SIM = Path(__file__).resolve().parent
#: The engine sources every kernel depends on (beside the loop and the case's modules).
_ENGINE_SOURCES = ("loop.py", "kernels.py", "_rng.py", "geometry.py")
#: The lanes engine's (:mod:`swarmkit.sim.loop_lanes`), whose kernels are separate modules.
_LANES_SOURCES = ("loop_lanes.py", "lanes.py", "kernels.py", "_rng.py", "geometry.py")


def mark_used(path: str | os.PathLike[str]) -> None:
    """Record a use of a cache file: its access time set to now, its modification time kept (Python's
    ``.pyc`` check reads it), so ``swarmkit cache prune`` keeps kernels in use even on ``noatime`` mounts.
    Best effort: a read-only cache only loses the record."""
    with contextlib.suppress(OSError):
        st = os.stat(path)
        os.utime(path, ns=(time.time_ns(), st.st_mtime_ns))


def parts_for(module_name: str) -> Parts:
    """The parts a copy of the loop called ``module_name`` binds (the unbound placeholder for others)."""
    return _BOUND.get(module_name, _UNBOUND)


def kernel_dir() -> Path:
    """Where the loop's copies are written (module docstring)."""
    if os.environ.get("SWARMKIT_KERNEL_DIR"):
        return Path(os.environ["SWARMKIT_KERNEL_DIR"])
    if os.environ.get("NUMBA_CACHE_DIR"):
        return Path(os.environ["NUMBA_CACHE_DIR"]) / "swarmkit-kernels"
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "swarmkit" / "kernels"


def _source_of(fn: Any) -> bytes:
    py = getattr(fn, "py_func", fn)
    try:
        return Path(inspect.getsourcefile(py) or "").read_bytes()
    except (OSError, TypeError):  # no file (defined interactively): its own source, or its code
        try:
            return inspect.getsource(py).encode()
        except (OSError, TypeError):
            return py.__code__.co_code


def _parts(controller: Controller, fitness: Fitness, profile: bool = False) -> Parts:
    from swarmkit.sim import kernels as K

    return Parts(
        init=controller.init,
        control=controller.control,
        pair=controller.pair if controller.pair is not None else K.no_pair,
        begin_step=controller.begin_step if controller.begin_step is not None else K.no_step_hook,
        end_step=controller.end_step if controller.end_step is not None else K.no_step_hook,
        fitness=fitness.function,
        oriented=controller.agent == "oriented",
        n_acc=controller.n_acc,
        item_radius=-1 if controller.item_radius is None else controller.index(controller.item_radius),
        profile=bool(profile),
    )


def kernel_name(controller: Controller, fitness: Fitness, profile: bool = False, lanes: bool = False) -> str:
    """The module name of the pair's kernel: names for a reader, a hash of its sources for the cache
    (``profile``: its profiling copy's; ``lanes``: the lanes engine's)."""
    import numba

    parts = _parts(controller, fitness, profile)
    h = hashlib.sha256()
    for name in _LANES_SOURCES if lanes else _ENGINE_SOURCES:
        h.update((_SIM / name).read_bytes())
    for fn in (parts.init, parts.control, parts.pair, parts.begin_step, parts.end_step, parts.fitness):
        py = getattr(fn, "py_func", fn)
        h.update(f"{py.__module__}.{py.__qualname__}".encode())
        h.update(_source_of(fn))
    key = (parts.oriented, parts.n_acc, parts.item_radius, numba.__version__)
    h.update(repr(key + ((True,) if profile else ())).encode())  # the engines' hashes as before
    label = f"{controller.name}_{fitness.name}" + ("_profile" if profile else "")
    label += "_lanes" if lanes else ""
    slug = re.sub(r"[^0-9A-Za-z]+", "_", label)
    return f"swarmkit_kernel_{slug}_{h.hexdigest()[:16]}"


def kernel(
    controller: Controller, fitness: Fitness, *, profile: bool = False, lanes: bool = False
) -> ModuleType:
    """The compiled kernel module of (controller, fitness), composed on first use in this process.

    Its functions (:mod:`swarmkit.sim.loop`): ``init_batch``, ``advance_batch``, ``batch_fitness``,
    ``control_external``, ``log_sample``, ``run_fitness``. ``profile``: the loop's profiling copy, whose
    ``profile_batch`` also sums each phase's cycles (benchmarks/bench_phases.py); the engines' copy compiles
    the profiling code away. ``lanes``: the lanes engine's kernel (:mod:`swarmkit.sim.loop_lanes`: its
    ``advance_lanes``), composed from the same parts.
    """
    name = kernel_name(controller, fitness, profile, lanes)
    module = sys.modules.get(name)
    if module is not None:
        return module
    _BOUND[name] = _parts(controller, fitness, profile)
    return load_generated(name, (_SIM / ("loop_lanes.py" if lanes else "loop.py")).read_text())


def load_generated(name: str, text: str) -> ModuleType:
    """The module ``name`` of source ``text``, written to the kernel folder (atomically, only when it
    differs: a file of that name is numba's cache key) and imported, its use recorded (:func:`mark_used`);
    the one already imported in this process if there is one. Also :mod:`swarmkit.sim.codegen`'s."""
    module = sys.modules.get(name)
    if module is not None:
        return module
    path = kernel_dir() / f"{name}.py"
    if not path.is_file() or path.read_text() != text:
        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_text(path, text)
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[name]
        raise
    mark_used(path)
    return module
