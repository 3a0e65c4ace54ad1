"""What each job of the workflow costs, from unit costs; and the projected wall time of a run.

One costing for every projection: ``benchmarks/bench_reproduce.py`` measures its unit costs by running the
real commands on samples, ``swarmkit estimate`` derives them from a short calibration
(:mod:`swarmkit.eta.calibrate`), and both turn them into per-job costs here (:func:`job_cost`) and schedule
them with :mod:`swarmkit.eta.schedule` (:func:`project`). ``swarmkit progress`` weights a running workflow's
jobs by the same costs.

Unit costs are per case (``units[case][key]``, each a :class:`Cost`), at the config's scale:

- ``sim_one`` (a dataset job with one run: start-up and a run), ``sim_per_run``, ``combine_one``,
  ``combine_per_run``, ``pymunk_per_run`` (one run of the mean training swarm under pymunk, one process);
- ``model1_train_per_run`` (training on one run, all epochs), ``model1_point_per_val_run`` (one learning-curve
  point on one validation run), ``members_per_run`` (the K - 1 ensemble networks on one training run);
  ``startup_torch`` (optional: the start-up of a training job; else ``sim_one``);
- ``bench_one``, ``bench_per_run``, ``bench_pymunk_per_run``;
- ``init_<variant>`` and ``gen_<variant>`` for ``standard`` and ``model-based``: the initial population's
  evaluation and one generation.

A job of any other rule (figures, Model 2, S_des, the optimisers, verification, reports, online learning)
costs ``light``: a start-up (its imports), its compute not measured.
"""

from __future__ import annotations

import collections
import os
from dataclasses import dataclass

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


def _workers(one_process: Cost, threads: int) -> Cost:
    """A cost measured with one pymunk worker, spread over the job's worker processes (CPU unchanged;
    ``threads`` is already capped at the cores by the dry run)."""
    return Cost(one_process.wall / max(threads, 1), one_process.cpu)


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


def job_cost(
    job: Job, units: dict, light: Cost, config: dict, growth: dict | None = None
) -> tuple[Cost, bool]:
    """(Cost of one job, whether it is measured rather than a start-up-only assumption)."""
    c = job.wildcards.get("case")
    u = units.get(c) if c else None
    ds = config["datasets"]
    if u is None:
        return light, False
    if job.rule in ("simulate_shard", "simulate_dataset"):
        d = ds[job.wildcards["dataset"]]
        runs = d["runs"] / d["shards"]
        if d["engine"] == "pymunk":
            return u["sim_one"] + _workers(u["pymunk_per_run"].scaled(runs), job.threads), True
        return u["sim_one"] + u["sim_per_run"].scaled(runs - 1), True
    if job.rule == "combine_dataset":
        return u["combine_one"] + u["combine_per_run"].scaled(ds[job.wildcards["dataset"]]["runs"]), True
    start = u.get("startup_torch", u["sim_one"])
    if job.rule == "train_model1":
        m = config["model1"]
        n_train = ds["train"]["runs"]
        val = sum(ds[v]["runs"] for v in ("vs1", "vs2", "vs3") if v in ds)
        points = n_train / m["record_every"]
        return (
            start
            + u["model1_train_per_run"].scaled(n_train)
            + u["model1_point_per_val_run"].scaled(points * val),
            True,
        )
    if job.rule == "train_model1_members" and "members_per_run" in u:
        return start + u["members_per_run"].scaled(ds["train"]["runs"]), True
    if job.rule == "evolve":
        variant = job.wildcards["variant"]
        k = (growth or {}).get(c, {}).get(variant, 1.0)
        return u[f"init_{variant}"] + u[f"gen_{variant}"].scaled(generations_of(config, c) * k), True
    b = config["benchmark"]
    if job.rule in ("benchmark_pr", "benchmark_pr_paper", "benchmark_evolved"):
        return u["bench_one"] + u["bench_per_run"].scaled(b["runs"] - 1), True
    if job.rule == "benchmark_random":
        runs = b["random_policies"] * b["runs_per_random_policy"]
        return u["bench_one"] + u["bench_per_run"].scaled(runs - 1), True
    if job.rule == "benchmark_pymunk":
        series = job.wildcards.get("series", "")
        runs = b["random_policies"] * b["runs_per_random_policy"] if series == "random" else b["runs"]
        return u["bench_one"] + _workers(u["bench_pymunk_per_run"].scaled(runs), job.threads), True
    return light, False


def job_costs(
    jobs: list[Job], units: dict, light: Cost, config: dict, growth: dict | None = None
) -> tuple[dict[int, Cost], collections.Counter]:
    """{jobid: Cost} of every job, and how many jobs per rule are priced at a start-up only."""
    costs: dict[int, Cost] = {}
    unmeasured: collections.Counter = collections.Counter()
    for j in jobs:
        cost, measured = job_cost(j, units, light, config, growth)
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
    "generation_growth",
    "generations_of",
    "job_cost",
    "job_costs",
    "job_seconds",
    "project",
]
