"""The default ``swarmkit check-case``'s runs at the case's own scale (:func:`check_at_scale`).

Why a module of its own: the quick check (:mod:`swarmkit.evaluate.check_case`) runs two short batches; a
fault that shows only in a crowd, in one region or late in a run passes it. These runs go on at the case's
scale: its benchmark swarm for its duration, started in each quarter and the centre of its arena, in the
arena shrunk to 1/2 and 1/4 of its width, and at the training's swarm sizes (:func:`scenarios`), within a
wall-clock budget that a spent scenario reports as a SKIP, never as a pass.
"""

from __future__ import annotations

import re
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from swarmkit.evaluate.checks import ARRAYS, FAIL, PASS, SKIP, Check, _Checks, _Fail

if TYPE_CHECKING:
    from swarmkit.cases.base import CaseStudy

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


__all__ = ["DEFAULT_BUDGET", "Scenario", "Setup", "check_at_scale", "scenarios"]
