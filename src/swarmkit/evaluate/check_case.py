"""``swarmkit check-case``: is a case module's case study usable by every tool? (as Gymnasium's
``check_env`` is for an environment)

A case study is declarative (:class:`swarmkit.cases.base.CaseStudy`), and most mistakes in a new one show up
only deep inside a job: a duplicated state label in a figure, a policy of the wrong shape in Model 2, a
controller parameter the engine rejects, an engine that writes states outside ``0..n_states-1``. This module
checks the declarations first, then, for a case swarmkit can simulate (``case.simulable``), runs a short
batch in both engines (:func:`swarmkit.sim.engine.simulate` and :func:`swarmkit.sim.rigid.simulate`): the
logged states stay in range (or -1 before a robot's first decision), the fitness is finite, and the same seeds
give the same arrays twice (:func:`check_simulation`, all of ``--quick``). A fault that shows only in a crowd,
in one region or late in a run passes that, so the default goes on at the case's own scale
(:func:`check_at_scale`, :func:`scenarios`): its benchmark swarm for its duration, started in each quarter
and the centre of its arena, in the arena shrunk to 1/2 and 1/4 of its width, and at the training's swarm
sizes, within a wall-clock budget. A data-only case (no controller: its datasets are imported) gets the
declaration checks only.

Each check is one :class:`Check` (PASS, FAIL with the reason, or SKIP); :func:`check_case` returns them all,
never raising for a fault of the case.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

from swarmkit.evaluate.check_at_scale import DEFAULT_BUDGET, check_at_scale
from swarmkit.evaluate.checks import ARRAYS, FAIL, PASS, SKIP, Check, _Checks, _Fail, _run

if TYPE_CHECKING:
    from swarmkit.cases.base import CaseStudy

#: A case name is a path segment and a Snakemake wildcard value: letters, digits, ``_`` and ``-``.
NAME_PATTERN = re.compile(r"[A-Za-z0-9][A-Za-z0-9_-]*")
POLICY_KINDS = ("bernoulli", "categorical")


def _labels(labels: Any, what: str) -> int:
    if not isinstance(labels, tuple | list) or not labels:
        raise _Fail(f"{what} must be a non-empty tuple of strings, got {labels!r}")
    for i, label in enumerate(labels):
        if not isinstance(label, str) or not label.strip():
            raise _Fail(f"{what}[{i}] = {label!r} is not a non-empty string")
    seen: dict[str, int] = {}
    for i, label in enumerate(labels):
        if label in seen:
            raise _Fail(f"{what}[{i}] = {label!r} repeats {what}[{seen[label]}]")
        seen[label] = i
    return len(labels)


# ---------------------------------------------------------------------------------------- declarations
def check_declarations(case: CaseStudy) -> list[Check]:
    """The checks that need no simulation: name, labels, policy kind and shape, parameters, numbers."""
    import numpy as np

    def name() -> str:
        if not isinstance(case.name, str) or not NAME_PATTERN.fullmatch(case.name):
            pattern = NAME_PATTERN.pattern
            raise _Fail(f"name {case.name!r} must match {pattern} (it names a folder and a wildcard)")
        if not isinstance(case.title, str) or not case.title.strip():
            raise _Fail("title must be a non-empty string")
        return f"{case.name!r}: {case.title}"

    def labels() -> str:
        n = _labels(case.state_labels, "state_labels")
        m = _labels(case.action_labels, "action_labels")
        return f"{n} state label(s), {m} action label(s), non-empty and unique"

    def kind() -> str:
        if case.policy_kind not in POLICY_KINDS:
            raise _Fail(f"policy_kind {case.policy_kind!r}: expected one of {', '.join(POLICY_KINDS)}")
        if case.policy_kind == "bernoulli" and case.n_actions != 1:
            raise _Fail(f"a bernoulli policy has exactly one action, this case has {case.n_actions}")
        if not isinstance(case.policy_meaning, str) or not case.policy_meaning.strip():
            raise _Fail("policy_meaning must say in words what policy[s, a] is")
        return f"{case.policy_kind}" + (" (one action)" if case.policy_kind == "bernoulli" else "")

    def shape() -> str:
        want = (len(case.state_labels), len(case.action_labels))
        if tuple(case.policy_shape) != want:
            raise _Fail(f"policy_shape {case.policy_shape} is not (states, actions) = {want}")
        policy = case.random_policy(np.random.default_rng(0))
        if policy.shape != want or policy.dtype != np.float64:
            raise _Fail(f"random_policy gives {policy.dtype} {policy.shape}, expected float64 {want}")
        if not (np.isfinite(policy).all() and (policy >= 0).all() and (policy <= 1).all()):
            raise _Fail("random_policy has entries outside [0, 1]")
        if case.policy_kind == "categorical" and not np.allclose(policy.sum(axis=1), 1.0):
            raise _Fail("random_policy's rows do not sum to 1 (categorical)")
        return f"policy_shape {want}; random_policy float64 {want}"

    def params() -> str:
        bad = [k for k, v in case.params.items() if isinstance(v, bool) or not _finite(v)]
        if bad:
            raise _Fail(f"parameter(s) {', '.join(bad)} are not finite numbers")
        same = case.with_params(**dict(case.params))
        if dict(same.params) != dict(case.params):
            raise _Fail("with_params(**params) does not give the same parameters back")
        if case.params:
            unknown = "swarmkit_check_case_unknown"
            try:
                case.with_params(**{unknown: 1.0})
            except Exception:  # noqa: BLE001 - the rejection is what is checked
                pass
            else:
                raise _Fail("with_params accepts an unknown parameter name")
        return f"{len(case.params)} parameter(s), finite; with_params validates names" + (
            "" if case.simulable else " (the engine's own checks: not simulable)"
        )

    def numbers() -> str:
        problems = []
        if not _finite(case.duration) or case.duration <= 0:
            problems.append(f"duration={case.duration!r} must be > 0 s")
        for key in ("train_max_robots", "benchmark_robots", "model1_hidden", "evolution_generations"):
            value = getattr(case, key)
            if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
                problems.append(f"{key}={value!r} must be a whole number >= 1")
        if not _finite(case.model1_lr) or case.model1_lr <= 0:
            problems.append(f"model1_lr={case.model1_lr!r} must be > 0")
        threshold = getattr(case, "edge_threshold", None)
        if threshold is not None and (not _finite(threshold) or not 0 <= threshold < 1):
            problems.append(f"edge_threshold={threshold!r} must lie in [0, 1)")
        if problems:
            raise _Fail("; ".join(problems))
        return (
            f"duration {case.duration:g} s, swarms 1..{case.train_max_robots} (training), "
            f"{case.benchmark_robots} (benchmark), Model 1 {case.model1_hidden} hidden, lr {case.model1_lr:g}"
        )

    checks = [
        _run("name", name),
        _run("labels", labels),
        _run("policy kind", kind),
        _run("shapes", shape),
        _run("parameters", params),
        _run("numbers", numbers),
    ]
    if case.simulable:
        checks.append(_run("benchmark arena", lambda: _arena(case)))
    return checks


def _finite(value: Any) -> bool:
    try:
        return math.isfinite(float(value))
    except (TypeError, ValueError):
        return False


def _arena(case: CaseStudy) -> str:
    import numpy as np

    from swarmkit.sim.arenas import make_arena

    spec = getattr(case, "benchmark_arena", "square20")
    arena = make_arena(spec, np.random.default_rng(0))
    return f"{spec!r} ({len(arena.walls)} walls)"


# ---------------------------------------------------------------------------------------- simulation
#: The quick check (``swarmkit check-case --quick``, and the first runs of the default): two runs of this
#: many robots for this many seconds in the 10 m square, in each engine, each simulated twice.
QUICK_ROBOTS = 5
QUICK_DURATION = 1.0


def _runs(case: CaseStudy, robots: int, seed: int) -> list[Any]:
    """Two runs of ``robots`` robots in the 10 m square, random policies, fixed seeds (fresh objects)."""
    import numpy as np

    from swarmkit.sim.arenas import square
    from swarmkit.sim.engine import RunSpec

    arena = square(10.0, "square10")
    return [
        RunSpec(
            n_robots=robots,
            policy=case.random_policy(np.random.default_rng([seed, i])),
            arena=arena,
            seed=np.random.SeedSequence(seed, spawn_key=(i,)),
        )
        for i in range(2)
    ]


def _one_engine(case: CaseStudy, engine: str, robots: int, duration: float, seed: int) -> str:
    import numpy as np

    if engine == "numba":
        from swarmkit.sim.engine import simulate

        def sim() -> Any:
            return simulate(case, _runs(case, robots, seed), duration)
    else:
        from swarmkit.sim import rigid

        def sim() -> Any:
            return rigid.simulate(case, _runs(case, robots, seed), duration, processes=1)

    first = sim()
    states = np.asarray(first.log_state)
    bad = states[(states < -1) | (states >= case.n_states)]
    if bad.size:
        raise _Fail(f"logged states {sorted(set(bad.tolist()))[:5]} are outside -1..{case.n_states - 1}")
    if not np.isfinite(first.fitness).all() or not np.isfinite(first.log_fitness).all():
        raise _Fail(f"fitness is not finite: {first.fitness.tolist()}")
    counts = np.asarray(first.counts)
    want = (2, case.n_actions + 1, case.n_states, case.n_states)
    if counts.shape != want or (counts < 0).any():
        raise _Fail(f"transition counts have shape {counts.shape} (expected {want}) or negative entries")
    second = sim()
    differ = [a for a in ARRAYS if not np.array_equal(getattr(first, a), getattr(second, a), equal_nan=True)]
    if differ:
        raise _Fail(f"the same seeds gave different {', '.join(differ)}")
    decided = int((states >= 0).sum())
    return (
        f"2 runs x {robots} robots x {duration:g} s: states in -1..{case.n_states - 1} "
        f"({decided} robot-samples with a state), fitness finite {np.round(first.fitness, 3).tolist()}, "
        "the same seeds give the same arrays"
    )


def check_simulation(
    case: CaseStudy,
    *,
    robots: int = QUICK_ROBOTS,
    duration: float = QUICK_DURATION,
    seed: int = 0,
    engines: Sequence[str] = (),
) -> list[Check]:
    """The quick check: a short batch in each engine (default both); one SKIP for a data-only case."""
    if not case.simulable:
        return [
            Check(
                "simulation",
                SKIP,
                "data-only case (no controller): the declarations are checked, nothing is simulated",
            )
        ]
    engines = tuple(engines) or ("numba", "pymunk")
    return [
        _run(f"engine {engine}", lambda e=engine: _one_engine(case, e, robots, duration, seed))
        for engine in engines
    ]


def check_case(
    case: CaseStudy,
    *,
    quick: bool = False,
    robots: int | None = None,
    duration: float | None = None,
    seed: int = 0,
    engines: Sequence[str] = (),
    budget: float = DEFAULT_BUDGET,
    progress: Callable[[str], None] | None = None,
    on_check: Callable[[Check], None] | None = None,
    **scale: Any,
) -> list[Check]:
    """Every check of ``case``: the declarations, then (where they pass) the quick runs (``robots``,
    ``duration``: 5 and 1 s unless given with ``quick``), then, unless ``quick``, the runs at the case's own
    scale (:func:`check_at_scale`: ``robots`` and ``duration`` are their swarm size and time, the case's
    benchmark ones unless given; ``scale``: ``arena``, ``train_robots``) within ``budget`` seconds.
    ``on_check`` gets each Check as soon as it is made (the command prints it)."""
    checks = _Checks(on_check)
    checks.extend(check_declarations(case))
    if any(c.status == FAIL for c in checks):
        checks.append(Check("simulation", SKIP, "not run: a declaration check failed"))
        return list(checks)
    if quick:
        checks.extend(
            check_simulation(
                case,
                robots=QUICK_ROBOTS if robots is None else robots,
                duration=QUICK_DURATION if duration is None else duration,
                seed=seed,
                engines=engines,
            )
        )
        return list(checks)
    checks.extend(check_simulation(case, seed=seed, engines=engines))
    if any(c.status == FAIL for c in checks):
        return list(checks)
    return list(checks) + check_at_scale(
        case,
        budget=budget,
        seed=seed,
        progress=progress,
        on_check=on_check,
        robots=robots,
        duration=duration,
        engines=engines,
        **scale,
    )


__all__ = [
    "DEFAULT_BUDGET",
    "FAIL",
    "PASS",
    "SKIP",
    "Check",
    "check_case",
    "check_declarations",
    "check_simulation",
]
