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
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from swarmkit.cases.base import CaseStudy

PASS, FAIL, SKIP = "PASS", "FAIL", "SKIP"
#: A case name is a path segment and a Snakemake wildcard value: letters, digits, ``_`` and ``-``.
NAME_PATTERN = re.compile(r"[A-Za-z0-9][A-Za-z0-9_-]*")
POLICY_KINDS = ("bernoulli", "categorical")


@dataclass(frozen=True)
class Check:
    name: str
    status: str  # PASS | FAIL | SKIP
    detail: str

    def line(self) -> str:
        return f"{self.status} {self.name}: {self.detail}"


class _Fail(Exception):
    """A check's failure, with its reason."""


def _run(name: str, fn: Callable[[], str]) -> Check:
    """One check: ``fn`` returns what passed, raises :class:`_Fail` (or anything else) for what failed."""
    try:
        return Check(name, PASS, fn())
    except _Fail as exc:
        return Check(name, FAIL, str(exc))
    except Exception as exc:  # noqa: BLE001 - a check reports whatever the case makes the tools raise
        return Check(name, FAIL, f"{type(exc).__name__}: {exc}")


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
#: The default check's time budget [s] for its runs at the case's own scale (after the quick runs, which
#: include any compile): ``swarmkit check-case --budget``.
DEFAULT_BUDGET = 300.0
#: The budget's clock (a test gives its own).
_monotonic = time.monotonic
#: Steps between two looks at the budget and the progress line (5 simulated seconds).
CHUNK_STEPS = 100
#: The arenas of the training and validation sets at the paper's scale (train and VS1 square20, VS2
#: square10, VS3 random rooms): the "swarm sizes" runs use each, with the case's benchmark arena.
DATASET_ARENAS = ("square20", "square10", "random")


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


ARRAYS = ("fitness", "log_fitness", "log_x", "log_y", "log_heading", "log_state", "counts", "n_decisions")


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


# ---------------------------------------------------------------------------------------- at scale
@dataclass(frozen=True)
class Setup:
    """One run of a scenario: its swarm size, its arena (whose spawn box is where the robots, and any items
    the case places, start) and the two in words."""

    n_robots: int
    arena: Any
    where: str

    def describe(self) -> str:
        return f"{self.n_robots} robot{'s' if self.n_robots != 1 else ''} {self.where}"


@dataclass(frozen=True)
class Scenario:
    """A batch of runs of one engine: the check ``name`` (``"numba: start regions"``) reports it."""

    name: str
    engine: str
    duration: float
    runs: tuple[Setup, ...]
    what: str  # what the runs vary, in words
    #: whether run 0 is simulated again on its own, to compare every array (the seeds' determinism)
    repeat: bool = False

    def summary(self) -> str:
        sizes = sorted({s.n_robots for s in self.runs})
        robots = f"{sizes[0]}" if len(sizes) == 1 else f"{sizes[0]}-{sizes[-1]}"
        runs = f"{len(self.runs)} run{'s' if len(self.runs) != 1 else ''}"
        return f"{runs} x {robots} robots x {self.duration:g} s, {self.what}"


def _region(arena: Any, box: tuple[float, float, float, float], label: str) -> Any:
    """``arena`` with robots (and items) spawned in ``box`` only."""
    from swarmkit.sim.arenas import Arena

    return Arena(name=f"{arena.name} ({label})", walls=arena.walls, spawn_box=box, reach=arena.reach)


def _scaled(arena: Any, factor: float) -> Any:
    """``arena``'s walls scaled by ``factor`` about the centre of their bounding box."""
    import numpy as np

    from swarmkit.sim.arenas import Arena

    xmin, xmax, ymin, ymax = arena.bounds
    centre = np.array([(xmin + xmax) / 2, (ymin + ymax) / 2] * 2)
    return Arena.from_walls(f"{arena.name} x{factor:g}", (arena.walls - centre) * factor + centre)


def _regions(arena: Any) -> list[tuple[Any, str]]:
    """Each quarter of ``arena``'s spawn box and its centre (the middle half of each side)."""
    x0, x1, y0, y1 = arena.spawn_box
    cx, cy, qx, qy = (x0 + x1) / 2, (y0 + y1) / 2, (x1 - x0) / 4, (y1 - y0) / 4
    boxes = {
        "north-east quarter": (cx, x1, cy, y1),
        "north-west quarter": (x0, cx, cy, y1),
        "south-west quarter": (x0, cx, y0, cy),
        "south-east quarter": (cx, x1, y0, cy),
        "centre": (cx - qx, cx + qx, cy - qy, cy + qy),
    }
    return [
        (_region(arena, box, label), f"starting in the {label} of {arena.name}")
        for label, box in boxes.items()
    ]


def scenarios(
    case: CaseStudy,
    *,
    robots: int | None = None,
    duration: float | None = None,
    arena: str | None = None,
    train_robots: int | None = None,
    seed: int = 0,
    engines: Sequence[str] = (),
) -> list[Scenario]:
    """The default check's runs at the case's own scale: its benchmark swarm size (``robots``), duration and
    arena unless given. Per engine (numba first, then pymunk, which has fewer runs: it is the slower):

    - **benchmark**: the benchmark's own runs (robots spawned anywhere), run 0 simulated twice;
    - **start regions**: the swarm started in each quarter of the arena and in its centre (a fault tied to
      a place, or to a crowd at the start);
    - **densities**: the arena scaled to 1/2 and 1/4 of its width (4 and 16 times the density: many
      neighbours);
    - **swarm sizes**: 1, 2, half and all of the training sizes (``train_robots``, default the case's
      ``train_max_robots``) in the datasets' arenas (square20, square10, random rooms) and the benchmark's.
    """
    import math

    import numpy as np

    from swarmkit.sim.arenas import make_arena

    n_bench = int(robots if robots is not None else case.benchmark_robots)
    t = float(duration if duration is not None else case.duration)
    spec = str(arena if arena is not None else getattr(case, "benchmark_arena", "square20"))
    n_train = int(train_robots if train_robots is not None else case.train_max_robots)
    counter = iter(range(1_000_000))

    def new(name: str) -> Any:
        """The arena ``name`` names; a random one is drawn afresh (its own seed) for every run."""
        return make_arena(name, np.random.default_rng([seed, 7, next(counter)]))

    def per_engine(engine: str) -> list[Scenario]:
        numba = engine == "numba"
        bench_runs = 8 if numba else 2
        bench = tuple(
            Setup(n_bench, a, f"anywhere in {a.name}") for a in (new(spec) for _ in range(bench_runs))
        )
        regions = tuple(Setup(n_bench, a, where) for a, where in _regions(new(spec)))
        factors = (0.5, 0.5, 0.25, 0.25) if numba else (0.5, 0.25)
        dense = tuple(
            Setup(n_bench, _scaled(base, f), f"in {base.name} scaled to {f:g} of its width")
            for f, base in ((f, new(spec)) for f in factors)
        )
        sizes = sorted({1, min(2, n_train), max(1, math.ceil(n_train / 2)), n_train})
        arenas = list(dict.fromkeys((*DATASET_ARENAS, spec) if numba else ("square10", spec)))
        if not numba:
            sizes = sorted({1, n_train})
        sized = tuple(Setup(n, a, f"in {a.name}") for name in arenas for n in sizes for a in [new(name)])
        return [
            Scenario(
                f"{engine}: benchmark", engine, t, bench, f"anywhere in the benchmark arena {spec}", True
            ),
            Scenario(
                f"{engine}: start regions", engine, t, regions, f"each quarter and the centre of {spec}"
            ),
            Scenario(f"{engine}: densities", engine, t, dense, f"{spec} scaled to 1/2 and 1/4 of its width"),
            Scenario(
                f"{engine}: swarm sizes",
                engine,
                t,
                sized,
                f"sizes {', '.join(map(str, sizes))} of the training's 1..{n_train} in {', '.join(arenas)}",
            ),
        ]

    engines = tuple(engines) or ("numba", "pymunk")
    return [s for engine in ("numba", "pymunk") if engine in engines for s in per_engine(engine)]


class _Clock:
    """The budget's clock, and the progress line (``report``: a callable of one line, or None)."""

    def __init__(self, budget: float, report: Callable[[str], None] | None):
        self.start = _monotonic()
        self.budget = float(budget)
        self.report = report

    @property
    def elapsed(self) -> float:
        return _monotonic() - self.start

    @property
    def spent(self) -> bool:
        return self.elapsed >= self.budget

    def show(self, k: int, total: int, scenario: Scenario, t: float) -> None:
        if self.report is not None:
            self.report(
                f"check-case: {k}/{total} {scenario.name} ({scenario.summary()}): t = {t:g}/"
                f"{scenario.duration:g} s; {self.elapsed:.0f} s of the {self.budget:g} s budget"
            )


class _Stopped(Exception):  # noqa: N818 - not an error: the budget ran out
    """The budget was spent in the middle of a scenario, at simulated time ``t``."""

    def __init__(self, t: float, where: str):
        super().__init__(t)
        self.t = t
        self.where = where  # which runs: "its runs", "run 2 of 5"


def _specs(case: CaseStudy, scenario: Scenario, k: int, seed: int) -> list[Any]:
    """The scenario's runs: random policies, seeds of their own (scenario ``k``, run ``i``)."""
    import numpy as np

    from swarmkit.sim.engine import RunSpec

    return [
        RunSpec(
            n_robots=s.n_robots,
            policy=case.random_policy(np.random.default_rng([seed, 11, k, i])),
            arena=s.arena,
            seed=np.random.SeedSequence(seed, spawn_key=(11, k, i)),
        )
        for i, s in enumerate(scenario.runs)
    ]


#: The run a fault of :func:`swarmkit.sim.engine.check_run_time` names: "(first in run 3)", "(run 3)".
_FAULT_RUN = re.compile(r"\brun (\d+)\)")


def _advance(
    sim: Any, scenario: Scenario, rows: Sequence[int], clock: _Clock, k: int, total: int, again: bool = False
) -> None:
    """Advance ``sim`` (a Batch, or a RigidRun) to its end in chunks, looking at the budget between them;
    a fault the engine raises is a _Fail naming the run (``rows``: the scenario's runs ``sim`` holds) and
    when it happened."""
    from swarmkit.errors import SwarmkitError
    from swarmkit.sim.engine import STEPS_PER_SECOND

    while not sim.done:
        if clock.spent:
            n = len(scenario.runs)
            where = (
                "run 0 simulated again"
                if again
                else "every run"
                if len(rows) == n
                else f"run {rows[0]} (runs 0..{n - 1} run one at a time)"
            )
            raise _Stopped(sim.step / STEPS_PER_SECOND, where)
        before = sim.step / STEPS_PER_SECOND
        try:
            sim.advance(CHUNK_STEPS)
        except SwarmkitError as exc:
            found = _FAULT_RUN.search(str(exc))
            r = int(found.group(1)) if found and int(found.group(1)) < len(rows) else 0
            message = _FAULT_RUN.sub(f"run {rows[r]})", str(exc))  # the scenario's run number
            raise _Fail(
                f"run {rows[r]} ({scenario.runs[rows[r]].describe()}, a random policy), between t = "
                f"{before:g} and {sim.step / STEPS_PER_SECOND:g} s: {message}"
            ) from None
        clock.show(k, total, scenario, sim.step / STEPS_PER_SECOND)


def _check_arrays(case: CaseStudy, scenario: Scenario, states: Any, counts: Any, rows: Sequence[int]) -> None:
    """What the engines do not raise for: logged states outside -1..n_states-1, transition counts of the
    wrong shape or negative."""
    import numpy as np

    states, counts = np.asarray(states), np.asarray(counts)
    for r, row in enumerate(rows):
        bad = states[r][(states[r] < -1) | (states[r] >= case.n_states)]
        if bad.size:
            raise _Fail(
                f"run {row} ({scenario.runs[row].describe()}): logged states {sorted(set(bad.tolist()))[:5]} "
                f"are outside -1..{case.n_states - 1}"
            )
    want = (len(rows), case.n_actions + 1, case.n_states, case.n_states)
    if counts.shape != want or (counts < 0).any():
        raise _Fail(f"transition counts have shape {counts.shape} (expected {want}) or negative entries")


def _simulate_scenario(
    case: CaseStudy, scenario: Scenario, clock: _Clock, k: int, total: int, seed: int
) -> int:
    """Every run of ``scenario``; returns the robot-samples with a state. Raises _Fail or _Stopped."""
    import numpy as np

    specs = _specs(case, scenario, k, seed)
    if scenario.engine == "numba":
        from swarmkit.sim.engine import Batch

        rows = list(range(len(specs)))
        batch = Batch(case, specs, scenario.duration)
        _advance(batch, scenario, rows, clock, k, total)
        res = batch.result()
        _check_arrays(case, scenario, res.log_state, res.counts, rows)
        if scenario.repeat:  # every run of the scenario has the same swarm size: run 0's arrays compare
            again = Batch(case, specs[:1], scenario.duration)
            _advance(again, scenario, [0], clock, k, total, again=True)
            one = again.result()
            differ = [
                a
                for a in ARRAYS
                if not np.array_equal(np.asarray(getattr(res, a))[:1], getattr(one, a), equal_nan=True)
            ]
            if differ:
                raise _Fail(f"run 0 simulated again on its own gave different {', '.join(differ)}")
        return int((np.asarray(res.log_state) >= 0).sum())
    from swarmkit.sim.rigid import RigidRun

    decided = 0
    for i, spec in enumerate(specs):
        run = RigidRun(case, spec, scenario.duration)
        _advance(run, scenario, [i], clock, k, total)
        part = run.result()
        _check_arrays(case, scenario, part["log_state"][None], np.asarray(part["counts"])[None], [i])
        decided += int((part["log_state"] >= 0).sum())
        if scenario.repeat and i == 0:
            again = RigidRun(case, spec, scenario.duration)
            _advance(again, scenario, [0], clock, k, total, again=True)
            other = again.result()
            differ = [a for a in part if not np.array_equal(part[a], other[a], equal_nan=True)]
            if differ:
                raise _Fail(f"run 0 simulated twice gave different {', '.join(differ)}")
    return decided


def check_at_scale(
    case: CaseStudy,
    *,
    budget: float = DEFAULT_BUDGET,
    seed: int = 0,
    progress: Callable[[str], None] | None = None,
    on_check: Callable[[Check], None] | None = None,
    **scale: Any,
) -> list[Check]:
    """The default check's runs at the case's own scale (:func:`scenarios`; ``scale``: its ``robots``,
    ``duration``, ``arena``, ``train_robots``, ``engines``), one Check per scenario, within ``budget``
    seconds of wall time: the scenario the budget runs out in is a SKIP saying how far it got, and so is
    each one after it (what ran still passed or failed). ``progress`` gets a line after every chunk of
    simulated time (the scenario, its simulated time, the budget spent), ``on_check`` each Check as soon as
    it is made. Nothing for a data-only case."""
    if not case.simulable:
        return []
    plan = scenarios(case, seed=seed, **scale)
    clock = _Clock(budget, progress)
    checks = _Checks(on_check)
    for k, scenario in enumerate(plan, start=1):
        if clock.spent:
            checks.append(
                Check(
                    scenario.name, SKIP, f"not run: the {budget:g} s budget was spent ({scenario.summary()})"
                )
            )
            continue
        clock.show(k, len(plan), scenario, 0.0)
        try:
            decided = _simulate_scenario(case, scenario, clock, k, len(plan), seed)
        except _Stopped as stop:
            checks.append(
                Check(
                    scenario.name,
                    SKIP,
                    f"stopped by the {budget:g} s budget at t = {stop.t:g} of {scenario.duration:g} s of "
                    f"{stop.where} ({scenario.summary()}); no fault until then",
                )
            )
            continue
        except _Fail as exc:
            checks.append(Check(scenario.name, FAIL, str(exc)))
            continue
        except Exception as exc:  # noqa: BLE001 - a check reports whatever the case makes the tools raise
            checks.append(Check(scenario.name, FAIL, f"{type(exc).__name__}: {exc}"))
            continue
        checks.append(
            Check(
                scenario.name,
                PASS,
                f"{scenario.summary()}: states in -1..{case.n_states - 1} ({decided} robot-samples with a "
                "state), F_g finite"
                + ("; run 0 simulated again gives the same arrays" if scenario.repeat else ""),
            )
        )
    return list(checks)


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


class _Checks(list):
    """A list of Checks that hands each one to ``on_check`` as it is added."""

    def __init__(self, on_check: Callable[[Check], None] | None):
        super().__init__()
        self.on_check = on_check

    def append(self, check: Check) -> None:
        super().append(check)
        if self.on_check is not None:
            self.on_check(check)

    def extend(self, checks: Any) -> None:
        for check in checks:
            self.append(check)


__all__ = [
    "DEFAULT_BUDGET",
    "FAIL",
    "PASS",
    "SKIP",
    "Check",
    "Scenario",
    "Setup",
    "check_at_scale",
    "check_case",
    "check_declarations",
    "check_simulation",
    "scenarios",
]
