"""What a case study gives the engines: its controller and its fitness, as compiled functions.

A :class:`Controller` is a robot's behaviour in three compiled parts: its sensing hook (what a robot senses of
a neighbour beyond the count and the lattice term every controller gets), its decision and motion reference
(``control``: local state, action drawn from the policy row, the command a robot's agent follows), and its
start state (``init``). A :class:`Fitness` is the global performance F_g over one run's arrays. The engines
compose both with their step loop at compile time (:mod:`swarmkit.sim.compose`: one kernel per pair), so a
case of any module runs at the compiled engine's speed, and the fitness a case declares is the fitness the
engine computes: there is no name to mismatch.

Why plain numba functions of fixed signatures rather than subclasses: the step loop inlines them (a real
call per robot and step measured more than the physics), and a later engine that runs runs as SIMD lanes
can take the same functions. The signatures (:data:`SIGNATURES`) are checked when a Controller is made, so a
wrong one fails at import with the function's name, not deep inside numba's typing. docs/own-task.md shows
each part on a worked example; the built-in controllers are :mod:`swarmkit.controllers`.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Literal

import numpy as np

from swarmkit.errors import SwarmkitError

Agent = Literal["particle", "oriented"]

#: The parameters each compiled part takes, in order (the names are the documentation; only the count is
#: checked). ``world`` is a :class:`swarmkit.sim.kernels.World`; the arrays follow the run layout of
#: :mod:`swarmkit.sim.kernels`.
SIGNATURES: dict[str, tuple[str, ...]] = {
    "init": ("n", "params", "F", "I", "RS", "rng"),
    "control": (
        "n",
        "stepno",
        "X",
        "Y",
        "cs",
        "sn",
        "n_neighbours",
        "lattice_x",
        "lattice_y",
        "sensed",
        "cell",
        "F",
        "I",
        "RS",
        "acc",
        "params",
        "policy",
        "counts",
        "stats",
        "rng",
        "rcounts",
        "world",
        "ref",
    ),  # fmt: skip
    "pair": ("i", "j", "dx", "dy", "cs", "sn", "sensed", "F", "I", "params"),
    "begin_step": ("RS", "acc", "params"),
    "end_step": ("RS", "acc", "params"),
    "fitness": ("n", "F", "I", "RS", "params", "parent", "order"),
}


def function_name(fn: Any) -> str:
    """``module.qualname (file:line)`` of a (compiled) function, for messages that name a user's code (the
    file too: a case module loaded from a path has a generated module name)."""
    py = getattr(fn, "py_func", fn)
    name = f"{getattr(py, '__module__', '?')}.{getattr(py, '__qualname__', repr(fn))}"
    code = getattr(py, "__code__", None)
    return f"{name} ({code.co_filename}:{code.co_firstlineno})" if code is not None else name


def check_compiled(owner: str, part: str, fn: Any) -> None:
    """A SwarmkitError unless ``fn`` is a numba-compiled function taking the arguments of ``part``."""
    py = getattr(fn, "py_func", None)
    if py is None or not callable(getattr(fn, "compile", None)):
        raise SwarmkitError(
            f"{owner}: {part} = {function_name(fn)} is not a numba-compiled function; decorate it with "
            "@numba.njit (docs/own-task.md)"
        )
    expected = SIGNATURES[part]
    params = [
        p
        for p in inspect.signature(py).parameters.values()
        if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD) and p.default is p.empty
    ]
    if len(params) != len(expected):
        raise SwarmkitError(
            f"{owner}: {part} = {function_name(fn)} takes {len(params)} argument(s) "
            f"({', '.join(p.name for p in params)}); expected {len(expected)}: ({', '.join(expected)})"
        )


def whole_number(name: str, minimum: float = 0) -> Callable[[Mapping[str, float]], list[str]]:
    """A parameter check: ``name`` is a whole number >= ``minimum`` (for :attr:`Controller.checks`)."""

    def check(values: Mapping[str, float]) -> list[str]:
        v = values[name]
        return [] if v >= minimum and v == int(v) else [f"{name}={v:g} must be a whole number >= {minimum:g}"]

    return check


def probability(name: str) -> Callable[[Mapping[str, float]], list[str]]:
    """A parameter check: ``name`` lies in [0, 1] (for :attr:`Controller.checks`)."""

    def check(values: Mapping[str, float]) -> list[str]:
        v = values[name]
        return [] if 0.0 <= v <= 1.0 else [f"{name}={v:g} must lie in [0, 1]"]

    return check


@dataclass(frozen=True)
class Controller:
    """A robot controller the engines can run (module docstring; docs/own-task.md).

    Attributes:
        name: short name, for messages and the compiled kernel's file name.
        agent: ``"particle"`` (``control`` returns a global-frame velocity command, box-clipped at 1 m/s per
            axis) or ``"oriented"`` (it returns a forward speed, clipped at 0.5 m/s, and a yaw rate).
        params: parameter name -> default, in the order of the packed ``params`` vector the compiled parts
            index (None: no default, each case gives it). A case's ``params`` override these.
        init: ``init(n, params, F, I, RS, rng)``: the controller's state of robots 0..n-1 and its run scalars
            at t = 0 (the engine has set positions, headings, zeros, and ``I[I_ST] = -1``).
        control: the step of robots 0..n-1, in index order (:data:`SIGNATURES`): for each, decide when it
            must (count the transition with :func:`swarmkit.sim.kernels.transition`), avoid walls, and write
            its motion reference into ``ref[0, i]``, ``ref[1, i]``. ``X``..``sensed`` are per-robot vectors
            (positions, cos and sin of the headings, neighbour counts, lattice vector, the ``pair`` hook's
            result), ``cell[0:2, i]`` the robot's wall-grid cell list (for the probes of
            :mod:`swarmkit.sim.kernels`).
        pair: sensing hook called for every pair of robots closer than the sensing range (None: none).
        begin_step, end_step: per-step hooks for run-level state (None: none), with ``acc`` a scratch vector
            of ``n_acc`` floats that lives for the step loop's call.
        float_fields, int_fields: rows of ``F`` and ``I`` the controller owns, from ``F_FREE``/``I_FREE``.
        run_scalars: length of ``RS``. counters: names of the run counters it keeps from ``S_FREE``.
        items: name of the parameter giving the number of items (food) in the arena (None: no items);
            item_radius: name of the parameter giving their pick-up radius (sizes the item grid).
        checks: parameter checks (each returns a list of problems), run when a case's values are packed.
        case_check: problems of a case with this controller (e.g. the state and action counts it needs).
        describe: extra snapshot entries of one run for animations, ``describe(F, I, RS, params, n)``.
        field_rows: named fields -> ("F" or "I", row) (a behaviour's, :mod:`swarmkit.sim.codegen`), read by
            :meth:`swarmkit.sim.engine.Batch.field`.
        parts: a behaviour's parts that return motions, by name (``act``, ``move``, ``step``), for the
            engine's message when one returns a motion that is not finite.
        reference_policies: hand-written policies of a sim-to-sim comparison, name -> function(case).
    """

    name: str
    agent: Agent
    params: Mapping[str, float | None]
    init: Any
    control: Any
    pair: Any = None
    begin_step: Any = None
    end_step: Any = None
    float_fields: int = 0
    int_fields: int = 0
    run_scalars: int = 0
    counters: tuple[str, ...] = ()
    n_acc: int = 0
    items: str | None = None
    item_radius: str | None = None
    checks: tuple[Callable[[Mapping[str, float]], list[str]], ...] = ()
    case_check: Callable[[Any], list[str]] | None = None
    describe: Callable[..., dict[str, Any]] | None = field(default=None, compare=False)
    field_rows: Mapping[str, tuple[str, int]] = field(default_factory=dict, compare=False)
    parts: Mapping[str, Any] = field(default_factory=dict, compare=False)
    reference_policies: Mapping[str, Callable[[Any], Any]] = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        owner = f"controller {self.name!r}"
        if self.agent not in ("particle", "oriented"):
            raise SwarmkitError(f"{owner}: agent={self.agent!r}; expected 'particle' or 'oriented'")
        object.__setattr__(self, "params", MappingProxyType(dict(self.params)))
        for part in ("init", "control", "pair", "begin_step", "end_step"):
            fn = getattr(self, part)
            if fn is not None or part in ("init", "control"):
                check_compiled(owner, part, fn)
        for key in (self.items, self.item_radius):
            if key is not None and key not in self.params:
                raise SwarmkitError(f"{owner}: item parameter {key!r} is not one of its params")
        for name in ("float_fields", "int_fields", "run_scalars", "n_acc"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                raise SwarmkitError(f"{owner}: {name}={v!r} must be a whole number >= 0")

    def index(self, param: str) -> int:
        """Position of ``param`` in the packed vector (for a controller module's constants)."""
        return list(self.params).index(param)

    def pack(self, values: Mapping[str, float], where: str) -> np.ndarray:
        """The packed float64 parameter vector for a case's ``values``, or one SwarmkitError naming
        ``where`` and every problem (unknown, missing or non-finite values, failed checks)."""
        unknown = sorted(set(values) - set(self.params))
        if unknown:
            raise SwarmkitError(
                f"{where}: unknown controller parameter(s) {', '.join(unknown)}; expected one of "
                f"{', '.join(sorted(self.params))}"
            )
        merged: dict[str, float] = {}
        for key, default in self.params.items():
            if key in values:
                raw = values[key]
            elif default is not None:
                raw = default
            else:
                raise SwarmkitError(f"{where}: controller parameter {key!r} is missing")
            try:
                value = float(raw)
            except (TypeError, ValueError):
                raise SwarmkitError(f"{where}: parameter {key}={raw!r} is not a number") from None
            if not math.isfinite(value):
                raise SwarmkitError(f"{where}: parameter {key}={value} is not a finite number")
            merged[key] = value
        problems = [p for check in self.checks for p in check(merged)]
        if problems:
            raise SwarmkitError(f"{where}: " + "; ".join(problems))
        return np.array(list(merged.values()), dtype=np.float64)

    def n_items(self, packed: np.ndarray) -> int:
        """Items in each run's arena for the packed parameters (0 without items)."""
        return 0 if self.items is None else int(packed[self.index(self.items)])


@dataclass(frozen=True)
class Fitness:
    """A global fitness F_g: ``function(n, F, I, RS, params, parent, order)`` -> float, over one run's arrays
    (``params`` is its controller's packed vector; ``parent``/``order`` are scratch int64 vectors of the run's
    size, ``order`` a permutation of 0..n-1 that the function may reorder).

    ``name`` is short (the kernel's file name, a report's key), ``label`` says what it measures (axis
    labels)."""

    name: str
    label: str
    function: Any

    def __post_init__(self) -> None:
        check_compiled(f"fitness {self.name!r}", "fitness", self.function)
