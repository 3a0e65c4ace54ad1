"""What each job of the workflow costs, from this machine's rates per unit of work; and the projected wall
time of a run.

One costing for every projection: ``benchmarks/bench_reproduce.py`` measures its rates by running the real
commands on samples, ``swarmkit estimate`` derives them from a short calibration
(:mod:`swarmkit.eta.calibrate`), and both turn them into per-job costs here (:func:`job_costs`) and schedule
them with :mod:`swarmkit.eta.schedule` (:func:`project`). ``swarmkit progress`` weights a running workflow's
jobs by the same costs.

What a job does is its step's own declaration, not its rule's name: the job's shell command (snakemake's dry
run prints it) names a ``swarmkit`` sub-command, whose :class:`~swarmkit.cli_steps.StepCommand` declares its
cost (``cost``: the amounts of :data:`~swarmkit.cli_steps.COST_UNITS` one call does, from the call's own
settings) and the datasets it writes (``makes``: read by the costs of the steps that read them, Model 1's).
A job costs its start-up (``starts[work.start]``) plus each amount times its case's rate
(``rates[case][unit]``, a :class:`Cost` per unit), the amounts that grow (an evolution's later generations)
times the growth of the job's case and variant, and the wall time spread over the work's workers.

A job whose step declares no cost (figures, Model 2, S_des, the optimisers, verification, reports, online
learning), or whose units the case's rates lack, costs ``starts["light"]``: a start-up (its imports), its
compute not measured.
"""

from __future__ import annotations

import collections
import graphlib
import os
import shlex
from dataclasses import dataclass
from typing import Any

from swarmkit.eta.schedule import Job, schedule, without_evolution

VARIANTS = ("standard", "model-based")


@dataclass
class Cost:
    """Wall and CPU seconds of one measurement."""

    wall: float
    cpu: float

    def scaled(self, k: float) -> Cost:
        return Cost(self.wall * k, self.cpu * k)

    def __add__(self, other: Cost) -> Cost:
        return Cost(self.wall + other.wall, self.cpu + other.cpu)

    def __sub__(self, other: Cost) -> Cost:
        return Cost(max(self.wall - other.wall, 0.0), max(self.cpu - other.cpu, 0.0))


# ------------------------------------------------------------------------------------------ declarations
def swarmkit_argv(shell: str) -> list[str] | None:
    """The words of the ``swarmkit`` command in a job's shell command (after ``swarmkit``, up to the first
    redirection, ``;``, ``&&`` or pipe; unexpanded ``$variables`` left out), or None when it runs none."""
    lex = shlex.shlex(shell, posix=True, punctuation_chars=True)
    lex.whitespace_split = True
    try:
        words = list(lex)
    except ValueError:  # unbalanced quotes
        return None
    for i, w in enumerate(words):
        if os.path.basename(w) == "swarmkit":
            out: list[str] = []
            for v in words[i + 1 :]:
                if v and all(ch in "();<>|&" for ch in v):
                    if out and out[-1].isdigit() and v[0] in "<>":
                        out.pop()  # the 2 of 2>
                    break
                if not v.startswith("$"):
                    out.append(v)
            return out
    return None


def _declaration(argv: list[str]) -> Any:
    """The StepCommand of ``swarmkit argv[0]``, or None (not a step, or one that declares no cost)."""
    from swarmkit.commands import COMMANDS, load

    if not argv or argv[0] not in COMMANDS:
        return None
    decl = load(COMMANDS[argv[0]].target)
    return decl if getattr(decl, "cost", None) is not None or getattr(decl, "makes", None) else None


def declared_work(jobs: list[Job]) -> dict[int, tuple[Any, str | None]]:
    """{jobid: (its step's declared :class:`~swarmkit.cli_steps.Work` or None, its case)}: each job's
    command parsed by its step's own parser, the datasets the earlier jobs make passed to the later ones."""
    from swarmkit.cli_steps import CostCall
    from swarmkit.errors import SwarmkitError

    made: dict[str, Any] = {}

    def data(folder: str) -> Any:
        return made.get(os.path.normpath(folder))

    out: dict[int, tuple[Any, str | None]] = {}
    by_id = {j.jobid: j for j in jobs}
    order = graphlib.TopologicalSorter({j.jobid: j.deps & by_id.keys() for j in jobs}).static_order()
    for j in (by_id[i] for i in order):  # each job after the jobs it waits for (their datasets made)
        case = j.wildcards.get("case")
        argv = swarmkit_argv(j.command) if j.command else None
        decl = _declaration(argv) if argv else None
        work = None
        if decl is not None:
            try:
                args, settings = decl.parse(argv[1:])
                call = CostCall(args, settings, data)
                case = getattr(args, "case", None) or case
                if decl.makes is not None:
                    made.update({os.path.normpath(k): v for k, v in decl.makes(call).items()})
                work = decl.cost(call) if decl.cost is not None else None
            except SwarmkitError:  # a command this version cannot read (or a case it does not know)
                work = None
        out[j.jobid] = (work, case)
    return out


def job_cost(
    work: Any, rates: dict[str, Cost] | None, starts: dict[str, Cost], threads: int = 1, growth: float = 1.0
) -> tuple[Cost, bool]:
    """(Cost of one job of declared ``work`` at its case's ``rates``, whether it is measured rather than a
    start-up-only assumption)."""
    light = starts["light"]
    if work is None or rates is None or not work.units() <= set(rates):
        return light, False
    cpu = wall = 0.0
    for amounts, k in ((work.amounts, 1.0), (work.growing, growth)):
        for unit, n in amounts.items():
            cpu += rates[unit].cpu * n * k
            wall += rates[unit].wall * n * k
    start = starts.get(work.start, light)
    return start + Cost(wall / max(min(work.workers, threads), 1), cpu), True


def generation_growth(logbooks: str, cases: list[str], first: int) -> dict[str, dict[str, float]]:
    """{case: {variant: mean wall_s of all generations / mean wall_s of the first ``first``}}, averaged over
    the reps' logbooks under ``logbooks``; a case or variant without logbooks is left out (factor 1)."""
    import glob

    import pandas as pd

    out: dict[str, dict[str, float]] = {}
    for c in cases:
        for variant in VARIANTS:
            files = sorted(glob.glob(os.path.join(logbooks, c, "evolution", f"{variant}_*.csv")))
            walls = [pd.read_csv(f)["wall_s"].to_numpy() for f in files]
            walls = [w for w in walls if len(w) > first]
            if walls:
                ratio = sum(w.mean() for w in walls) / sum(w[:first].mean() for w in walls)
                out.setdefault(c, {})[variant] = float(ratio)
    return out


def generations_of(config: dict, case: str) -> int:
    """The validated config's ``evolution.generations`` of ``case`` (a number or a mapping), else the case
    module's."""
    from swarmkit.workflow_config import config_value

    gens = config_value(config, "evolution.generations.{case}", case=case)
    if gens is None:
        from swarmkit.cases import get_case

        return int(get_case(case).evolution_generations)
    return int(gens)


def job_costs(
    jobs: list[Job], rates: dict[str, dict[str, Cost]], starts: dict[str, Cost], growth: dict | None = None
) -> tuple[dict[int, Cost], collections.Counter]:
    """{jobid: Cost} of every job (see the module docstring), and how many jobs per rule are priced at a
    start-up only. ``growth``: {case: {variant: factor of the later generations}}."""
    costs: dict[int, Cost] = {}
    unmeasured: collections.Counter = collections.Counter()
    works = declared_work(jobs)
    for j in jobs:
        work, case = works[j.jobid]
        k = (growth or {}).get(case, {}).get(work.growth, 1.0) if work is not None and work.growth else 1.0
        cost, measured = job_cost(work, rates.get(case) if case else None, starts, j.threads, k)
        costs[j.jobid] = cost
        j.measured = measured
        if not measured:
            unmeasured[j.rule] += 1
    return costs, unmeasured


def job_seconds(job: Job, cost: Cost, cores: int, clock: str = "cpu") -> float:
    """A job's projected wall time: ``cpu``, its CPU seconds over its threads (an idle machine, threads that
    scale); ``wall``, its measured wall time."""
    return cost.cpu / max(min(job.threads, cores), 1) if clock == "cpu" else cost.wall


@dataclass
class Projection:
    """A run's projection: its wall time, when the results that need no evolution are done, its core-seconds
    per rule, and the wall time without the rules' priorities (all seconds)."""

    makespan: float
    standalone: float
    core_seconds: dict[str, float]
    without_priorities: float
    finish: dict[int, float]

    @property
    def core_total(self) -> float:
        return sum(self.core_seconds.values())


def project(jobs: list[Job], costs: dict[int, Cost], cores: int, clock: str = "cpu") -> Projection:
    """Schedule ``jobs`` (their ``seconds`` set from ``costs``) on ``cores`` cores as snakemake would."""
    for j in jobs:
        j.seconds = job_seconds(j, costs[j.jobid], cores, clock)
    core_s: collections.Counter = collections.Counter()
    for j in jobs:
        core_s[j.rule] += j.seconds * min(j.threads, cores)
    finish: dict[int, float] = {}
    makespan = schedule(jobs, cores, finish=finish)
    early = max((finish[j.jobid] for j in without_evolution(jobs)), default=0.0)
    return Projection(makespan, early, dict(core_s), schedule(jobs, cores, priorities=False), finish)


__all__ = [
    "VARIANTS",
    "Cost",
    "Projection",
    "declared_work",
    "generation_growth",
    "generations_of",
    "job_cost",
    "job_costs",
    "job_seconds",
    "project",
    "swarmkit_argv",
]
