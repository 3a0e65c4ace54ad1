"""A robot behaviour in the paper's terms: per-robot functions over named fields (docs/own-task.md, level 3).

A case author writes small per-robot functions in plain Python and declares them in a :class:`Behaviour`:

- ``local_state(me, run, params) -> int``: the robot's local state (paper § 3: what it senses);
- ``act(me, action, run, params) -> motion``: what the robot does when it takes ``action`` (an action index,
  or :data:`IDLE` when a bernoulli policy says "do not act");
- optional ``move(me, run, params) -> motion`` (every step: change the motion held since the decision),
  ``pair(me, other, dx, dy, params) -> int`` (sensing of one neighbour, bits OR-ed into ``me.sensed``),
  ``on_start(me, run, params)`` (each robot at t = 0), ``begin_run``/``begin_step``/``end_step(run, params)``
  (run-level state).

The engine owns the rest: the loop over robots, the memory layout, *when* a robot decides (its state
changed, or its decision timer fired), drawing the action from the robot's policy row (bernoulli or
categorical), counting the transition under the action in force (the environment's when the robot was idle
or a wall interrupted it: :attr:`Behaviour.interrupt`), the random streams, the wall probes
(:attr:`Behaviour.walls`) and the lattice term. :mod:`swarmkit.sim.codegen` turns the functions into the
engines' compiled kernel: it rewrites ``me.timer`` into the engine's array element of this robot, so the
author never sees the layout, and a later engine with another layout (many runs as SIMD lanes) compiles the
same functions.

A behaviour that needs more (C's nest and food items) replaces ``local_state``/``act``/``move`` by one
``step(me, run, params) -> motion`` that decides itself with ``me.decide(state, under)``: the lower level,
the same names and checks (docs/own-task.md, "The lower level").

Motions are the value of :func:`velocity` (particle agents), :func:`forward` (oriented agents) or
:func:`stand_still`; the robot holds the latest one until its next decision (``me.held``).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Literal

import numba as nb

from swarmkit.errors import SwarmkitError
from swarmkit.sim import kernels as K

__all__ = [
    "ENVIRONMENT",
    "IDLE",
    "Behaviour",
    "Fitness",
    "forward",
    "stand_still",
    "velocity",
    "wrap_pi",
]

_JIT = {"cache": True, "error_model": "numpy"}

#: The action of a robot that takes none: a bernoulli policy's "do not act", and the action in force of a
#: robot that is idle or was interrupted by a wall. Its transitions are the environment's (paper § 3.2: the
#: matrix E), counted as the environment in Model 2 and written as -1 in tables.
IDLE = -1
#: The same value under the name the lower level's ``me.decide(state, under)`` reads best with.
ENVIRONMENT = -1

Walls = Literal["bounce", "turn", "none"]
Interrupt = Literal["until_decision", "one_step", "never"]


@nb.njit(inline="always", **_JIT)
def velocity(vx: float, vy: float) -> tuple[float, float]:
    """A particle agent's motion: the global-frame reference velocity (vx, vy) [m/s]. The engine adds the
    lattice term (when the behaviour asks for it) and box-clips each axis at 1 m/s."""
    return (float(vx), float(vy))


@nb.njit(inline="always", **_JIT)
def forward(speed: float, yaw_rate: float) -> tuple[float, float]:
    """An oriented agent's motion: forward speed [m/s] (clipped at 0.5 m/s) and yaw rate [rad/s]."""
    return (float(speed), float(yaw_rate))


@nb.njit(inline="always", **_JIT)
def stand_still() -> tuple[float, float]:
    """No motion: a zero velocity, or zero forward speed and yaw rate (either agent)."""
    return (0.0, 0.0)


#: ``wrap_pi(angle)``: ``angle`` [rad] wrapped to (-pi, pi] (the engine's own, compiled).
wrap_pi = K.wrap_pi


#: The motion primitives by agent (codegen refuses the other agent's).
MOTIONS: dict[str, tuple[Any, ...]] = {
    "particle": (velocity, stand_still),
    "oriented": (forward, stand_still),
}

#: A part's parameters, by name and in order: checked when a Behaviour is made.
PARTS: dict[str, tuple[str, ...]] = {
    "local_state": ("me", "run", "params"),
    "act": ("me", "action", "run", "params"),
    "move": ("me", "run", "params"),
    "step": ("me", "run", "params"),
    "pair": ("me", "other", "dx", "dy", "params"),
    "on_start": ("me", "run", "params"),
    "begin_run": ("run", "params"),
    "begin_step": ("run", "params"),
    "end_step": ("run", "params"),
    "fitness": ("swarm", "run", "params"),
}

_TYPES = {float: "float", int: "int", bool: "int", "float": "float", "int": "int"}


def _declared(owner: str, what: str, decl: Mapping[str, Any]) -> dict[str, str]:
    out: dict[str, str] = {}
    for name, kind in decl.items():
        if not isinstance(name, str) or not name.isidentifier() or name.startswith("_"):
            raise SwarmkitError(f"{owner}: {what} name {name!r} must be an identifier not starting with '_'")
        if kind not in _TYPES:
            raise SwarmkitError(f"{owner}: {what} {name!r} has type {kind!r}; expected float or int")
        out[name] = _TYPES[kind]
    return out


def check_part(owner: str, part: str, fn: Any) -> None:
    """A SwarmkitError naming the function (file:line) unless ``fn`` is a plain Python function whose
    parameters are exactly ``PARTS[part]`` (names and order)."""
    from swarmkit.sim.controller import function_name

    if not callable(fn) or not hasattr(fn, "__code__") or hasattr(fn, "py_func"):
        what = "a numba-compiled function" if hasattr(fn, "py_func") else repr(fn)
        raise SwarmkitError(
            f"{owner}: {part} = {function_name(fn)} is {what}; give the plain Python function (no "
            "@numba.njit): swarmkit compiles it with the engine (docs/own-task.md)"
        )
    code = fn.__code__
    names = code.co_varnames[: code.co_argcount]
    expected = PARTS[part]
    if tuple(names) != expected or code.co_kwonlyargcount or fn.__defaults__:
        raise SwarmkitError(
            f"{owner}: {part} = {function_name(fn)} takes ({', '.join(names)}); "
            f"expected ({', '.join(expected)})"
        )
    if code.co_freevars:
        raise SwarmkitError(
            f"{owner}: {part} = {function_name(fn)} is a closure (it reads {', '.join(code.co_freevars)} of "
            "an enclosing function); define it at module level"
        )


@dataclass(frozen=True)
class Behaviour:
    """A robot behaviour: its per-robot parts, its fields and the engine options it asks for.

    Attributes:
        name: short name (messages, the compiled kernel's file name).
        agent: ``"particle"`` (motions are :func:`velocity`) or ``"oriented"`` (:func:`forward`).
        params: parameter name -> default (None: each case gives it), read in parts as ``params.NAME``.
        local_state, act: the decision's two parts (module docstring); ``step`` replaces both (and ``move``).
        move, pair, on_start, begin_run, begin_step, end_step: optional parts (module docstring).
        fields: the robot's own fields, name -> ``float`` or ``int`` (``me.NAME``, zero at the start).
        run_fields: the run's own float values (``run.NAME``), zero at the start; counters: the run's
            integer counters (``run.NAME += 1``), reported by :meth:`swarmkit.sim.engine.Batch.counter`.
        decision_period: the parameter giving the steps between timer decisions (a robot also decides
            when its local state changes); None: only on a change of state.
        random_phase: True: each robot's timer starts at a random phase; a parameter's name: random when
            that parameter is non-zero; False: every timer starts in phase.
        walls: ``"bounce"`` (particle: a probe of 1.8 m along the held velocity; on a hit the robot turns
            to a random direction at the same speed and its action is interrupted), ``"turn"`` (oriented:
            two 2.5 m probes at +-45 deg; on a hit it stops and turns at 0.4 rad/s for that step) or
            ``"none"``. Independently, the engine stops a robot whose next second of motion would cross a
            wall (docs/fidelity.md E3), which interrupts its action too.
        lattice: add the lattice term (paper § 4: the equilibrium-distance interaction with neighbours) to
            every motion: True (particle: to the velocity; oriented: to speed and yaw rate), ``"forward"``
            (oriented: to the speed only) or False.
        interrupt: what counts as the environment's at a decision (docs/own-task.md, "Whose
            transition"): ``"until_decision"``: a wall stop interrupts the action until the robot decides
            again; ``"one_step"``: the action resumes on the next step, so only a stop in the step just
            before the decision counts; ``"never"``: walls never do (the action in force is the drawn one).
        items, item_radius: parameters giving the number of food items in the arena and their pick-up
            radius (``me.find_item``, ``me.take_item``), or None.
        checks, case_check, describe: as :class:`swarmkit.sim.controller.Controller`'s; ``describe``
            gets ``(fields, run, params, n)`` as dicts of arrays and numbers by name.
        reference_policies: name -> function(case) -> policy array: the hand-written policies a
            sim-to-sim comparison runs besides the random one (docs/design.md, "Sim-to-sim").
    """

    name: str
    agent: Literal["particle", "oriented"]
    params: Mapping[str, float | None]
    local_state: Callable[..., int] | None = None
    act: Callable[..., Any] | None = None
    move: Callable[..., Any] | None = None
    step: Callable[..., Any] | None = None
    pair: Callable[..., int] | None = None
    on_start: Callable[..., Any] | None = None
    begin_run: Callable[..., None] | None = None
    begin_step: Callable[..., None] | None = None
    end_step: Callable[..., None] | None = None
    fields: Mapping[str, Any] = field(default_factory=dict)
    run_fields: tuple[str, ...] = ()
    counters: tuple[str, ...] = ()
    decision_period: str | None = "decision_period"
    random_phase: bool | str = True
    walls: Walls = "none"
    lattice: bool | Literal["forward"] = False
    interrupt: Interrupt = "until_decision"
    items: str | None = None
    item_radius: str | None = None
    checks: tuple[Callable[[Mapping[str, float]], list[str]], ...] = ()
    case_check: Callable[[Any], list[str]] | None = None
    describe: Callable[..., dict[str, Any]] | None = field(default=None, compare=False)
    reference_policies: Mapping[str, Callable[[Any], Any]] = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        owner = f"behaviour {self.name!r}"
        if self.agent not in ("particle", "oriented"):
            raise SwarmkitError(f"{owner}: agent={self.agent!r}; expected 'particle' or 'oriented'")
        object.__setattr__(self, "params", MappingProxyType(dict(self.params)))
        object.__setattr__(self, "fields", MappingProxyType(_declared(owner, "field", self.fields)))
        object.__setattr__(self, "reference_policies", MappingProxyType(dict(self.reference_policies)))
        for what in ("run_fields", "counters"):
            names = tuple(getattr(self, what))
            _declared(owner, what[:-1].replace("_", " "), dict.fromkeys(names, float))
            object.__setattr__(self, what, names)
        if self.step is not None:
            extra = [p for p in ("local_state", "act", "move") if getattr(self, p) is not None]
            if extra:
                raise SwarmkitError(f"{owner}: step replaces {', '.join(extra)}: give step alone, or those")
        elif self.local_state is None or self.act is None:
            raise SwarmkitError(f"{owner}: needs local_state and act (or one step at the lower level)")
        for part in PARTS:
            fn = getattr(self, part, None)
            if fn is not None and part != "fitness":
                check_part(owner, part, fn)
        choices = {"walls": ("bounce", "turn", "none"), "interrupt": ("until_decision", "one_step", "never")}
        for key, allowed in choices.items():
            if getattr(self, key) not in allowed:
                raise SwarmkitError(f"{owner}: {key}={getattr(self, key)!r}; expected one of {allowed}")
        wanted = {"bounce": "particle", "turn": "oriented"}.get(self.walls)
        if wanted is not None and wanted != self.agent:
            raise SwarmkitError(f"{owner}: walls={self.walls!r} is for {wanted} agents, not {self.agent}")
        if self.lattice not in (True, False, "forward") or (
            self.lattice == "forward" and self.agent != "oriented"
        ):
            raise SwarmkitError(
                f"{owner}: lattice={self.lattice!r}; expected True, False or 'forward' (oriented)"
            )
        for key in ("items", "item_radius"):
            p = getattr(self, key)
            if p is not None and p not in self.params:
                raise SwarmkitError(f"{owner}: {key}={p!r} is not one of its params")
        for key in ("decision_period", "random_phase"):
            p = getattr(self, key)
            if isinstance(p, str) and p not in self.params:
                raise SwarmkitError(
                    f"{owner}: {key}={p!r} is not one of its params ({', '.join(self.params)})"
                )


@dataclass(frozen=True)
class Fitness:
    """A global performance F_g in the paper's terms: ``function(swarm, run, params) -> float``, a plain
    Python function over the whole swarm (``swarm.n``, ``swarm.x[i]``, ``swarm.NAME[i]`` for a field,
    ``swarm.clusters()``; ``run.NAME``; ``params.NAME``), compiled against the behaviour it runs with
    (:func:`swarmkit.sim.codegen.compile_fitness`, when a case pairs them)."""

    name: str
    label: str
    function: Callable[..., float]

    def __post_init__(self) -> None:
        check_part(f"fitness {self.name!r}", "fitness", self.function)
