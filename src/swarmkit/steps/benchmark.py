"""The ``benchmark`` step (paper Figs. 7-8): a policy file (or random policies) simulated over fresh runs,
F_g(t) of every run written as one Parquet table, and the table read back for the figures and reports.

The runs are simulated by :func:`swarmkit.evaluate.benchmark.benchmark_policies` (policies in, a table out);
this module reads the policy file and writes the table with the settings that produced it in its metadata."""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from swarmkit.cli_steps import THREADS, Call, CostCall, StepCommand, Work, arg, case_arg, steps_of
from swarmkit.settings import setting

if TYPE_CHECKING:
    from swarmkit.cases import CaseStudy

Path_ = str | os.PathLike[str]


@dataclass(frozen=True)
class Settings:
    series: str | None = setting(None, "series name in the table (None: Random, or Policy for a file)")
    runs: int = setting(
        100, "runs of the PR-optimised (and evolved) policy", config="benchmark.runs", minimum=1
    )
    random_policies: int = setting(
        100, "number of random policies with --policy random", config="benchmark.random_policies", minimum=1
    )
    robots: int | None = setting(
        None, "swarm size", config="case_overrides.{case}.benchmark_robots", minimum=1
    )
    duration: float | None = setting(
        None, "simulated time T [s]", config="case_overrides.{case}.duration", exclusive_minimum=0
    )
    arena: str | None = setting(
        None,
        "square20 | square10 | random | wall file (None: the case's benchmark_arena; the paper's: square20)",
        config="benchmark.arena.{case}",
    )
    seed: int = setting(0, "root seed", config="root_seed", minimum=0)
    engine: str = setting("numba", "simulation engine", choices=("numba", "pymunk"))
    progress: bool = setting(True, "a progress bar on stderr")


@dataclass(frozen=True)
class RandomSeries:
    """``benchmark.runs_per_random_policy`` of the workflow: the random series' ``--runs``."""

    runs_per_random_policy: int = setting(
        1, "runs of each random policy", config="benchmark.runs_per_random_policy", cli=False, minimum=1
    )


@dataclass(frozen=True)
class Resources:
    """``benchmark.threads`` of the workflow: each benchmark job's ``--threads`` (numba threads, or pymunk
    worker processes). 1, so that on -j2 two benchmarks run side by side between the 1-thread evolutions
    (a 2-thread job waits for two free cores at once); a run's result does not depend on it."""

    threads: int = setting(
        1,
        "threads of each benchmark job (numba threads, or pymunk worker processes); results do not depend on "
        "it. 1: on -j2 a 2-thread job waits for two free cores at once, which the 1-thread evolutions rarely "
        "leave",
        config="benchmark.threads",
        cli=False,
        minimum=1,
    )


@dataclass(frozen=True)
class Inputs:
    #: The case study, with its controller-parameter overrides applied.
    case: CaseStudy = case_arg()
    #: A policy file, or ``"random"`` for ``random_policies`` random policies.
    policy: Path_ = arg("policy file, or 'random' for random policies", flag="--policy")


@dataclass(frozen=True)
class Outputs:
    #: The benchmark table (Parquet).
    table: Path_ = arg("output Parquet file", flag="--out")


def run(
    settings: Settings,
    inputs: Inputs,
    outputs: Outputs,
    *,
    threads: int | None = None,
    on_progress: Callable[[int, int], None] | None = None,
) -> Path:
    """Benchmark the policy (or the random policies) and write the table atomically (``on_progress``:
    (runs done, runs in all), :func:`swarmkit.evaluate.benchmark.benchmark_policies`)."""
    from swarmkit.evaluate.benchmark import benchmark_policies, random_policies
    from swarmkit.sim.case import require_simulable

    s, case = settings, inputs.case
    require_simulable(case, "benchmark")
    if str(inputs.policy) == "random":
        policies = random_policies(case, s.random_policies, s.seed)
        series = s.series or "Random"
    else:
        from swarmkit.policy import read_policy

        policies = [read_policy(inputs.policy, case=case.name).matrix]
        series = s.series or "Policy"
    robots = s.robots if s.robots is not None else case.benchmark_robots
    duration = s.duration if s.duration is not None else case.duration
    arena = s.arena if s.arena is not None else case.benchmark_arena
    table = benchmark_policies(
        case,
        policies,
        runs_per_policy=s.runs,
        n_robots=robots,
        duration=duration,
        root_seed=s.seed,
        series=series,
        arena=arena,
        progress=s.progress,
        engine=s.engine,
        processes=threads,
        on_progress=on_progress,
    )
    config = {
        "case": case.name,
        "policy": str(inputs.policy),
        "series": series,
        "runs_per_policy": s.runs,
        "n_policies": len(policies),
        "robots": robots,
        "duration": duration,
        "arena": arena,
        "seed": s.seed,
        "params": dict(case.params),
    }
    if s.engine != "numba":
        config["engine"] = s.engine
    from swarmkit.evaluate.benchmark import write_benchmark

    return write_benchmark(outputs.table, table, config=config)


def _call(step: Callable[..., Path], c: Call) -> Path:
    from swarmkit.sim.threads import set_threads

    set_threads(c.kwargs["threads"])
    return step(c.settings, c.inputs, c.outputs, **c.kwargs)


def _job_name(c: Call) -> str:
    return f"benchmark {c.inputs.case.name} {c.settings.series or c.inputs.policy} ({c.settings.engine})"


def _cost(c: CostCall) -> Work:
    """Robot-steps: the runs (of every random policy) x the swarm size x the steps (pymunk: spread over its
    worker processes)."""
    s = c.settings
    runs = s.runs * (s.random_policies if str(c.args.policy) == "random" else 1)
    robots = s.robots if s.robots is not None else c.case().benchmark_robots
    duration = s.duration if s.duration is not None else c.case().duration
    robot_steps = runs * robots * steps_of(duration)
    if s.engine == "pymunk":
        return Work({"pymunk robot-step": robot_steps}, workers=c.args.threads or 1, start="numba")
    return Work({"benchmark robot-step": robot_steps}, start="numba")


#: ``swarmkit benchmark`` (swarmkit.cli_steps).
CLI = StepCommand(
    run,
    Settings,
    Inputs,
    Outputs,
    extra=(THREADS,),
    call=_call,
    progress=("run", _job_name),
    cost=_cost,
)
