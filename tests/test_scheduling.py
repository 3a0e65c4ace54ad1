"""The main job's schedule on -j2 (workflow/rules/priorities.smk, CHAIN_PRIORITY; docs/performance.md) and the
list scheduler that ``benchmarks/bench_reproduce.py`` projects it with (:mod:`swarmkit.eta.schedule`).

Why it matters: snakemake starts, among the jobs that fit the free cores, the set with the largest sum of
priorities; a job of the standalone framework must outrank any two evolutions together to run before them,
and must need one core only, for two 1-thread evolutions rarely leave two free at once.
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import pytest

from swarmkit.eta import schedule as br

ROOT = Path(__file__).resolve().parents[1]


def _job(i: int, seconds: float, threads: int = 1, deps=(), priority: float = 0.0, rule: str = "x"):
    return br.Job(rule, {}, [], [], threads, i, priority, set(deps), seconds)


def test_schedule_fills_the_cores_it_is_given() -> None:
    jobs = [_job(i, 10.0) for i in range(4)]
    assert br.schedule(jobs, 2) == pytest.approx(20.0)
    assert br.schedule(jobs, 4) == pytest.approx(10.0)
    assert br.schedule(jobs, 8) == pytest.approx(10.0)


def test_schedule_starts_higher_priority_first_and_reports_finish_times() -> None:
    jobs = [_job(0, 10.0, priority=0.0), _job(1, 1.0, priority=5.0), _job(2, 1.0, deps=[1], priority=5.0)]
    finish: dict[int, float] = {}
    makespan = br.schedule(jobs, 1, finish=finish)
    assert makespan == pytest.approx(12.0)
    assert finish == pytest.approx({1: 1.0, 2: 2.0, 0: 12.0})


def test_without_evolution_drops_every_job_downstream_of_an_evolve_job() -> None:
    jobs = [
        _job(0, 1.0, rule="simulate_shard"),
        _job(1, 1.0, rule="evolve"),
        _job(2, 1.0, deps=[1], rule="benchmark_evolved"),
        _job(3, 1.0, deps=[2], rule="figure"),
        _job(4, 1.0, deps=[0], rule="figure"),
    ]
    assert [j.jobid for j in br.without_evolution(jobs)] == [0, 4]


NO_SNAKEMAKE = shutil.which("snakemake", path=str(Path(sys.executable).parent)) is None


@pytest.mark.skipif(NO_SNAKEMAKE, reason="snakemake is not installed beside this Python")
def test_paper_scale_jobs_that_need_no_evolution_outrank_two_evolutions_on_one_thread() -> None:
    jobs = br.dag_jobs(ROOT / "config" / "config.yaml", workdir=ROOT)
    evolutions = sorted(j.priority for j in jobs if j.rule == "evolve")
    assert len(evolutions) == 24
    early = br.without_evolution(jobs)
    assert {"simulate_shard", "train_model1", "verify_policy", "benchmark_pymunk", "online"} <= {
        j.rule for j in early
    }
    assert all(j.priority > evolutions[-1] + evolutions[-2] for j in early), [
        (j.rule, j.priority) for j in early if j.priority <= evolutions[-1] + evolutions[-2]
    ]
    assert all(j.threads == 1 for j in early), [(j.rule, j.threads) for j in early if j.threads != 1]
    late = [j for j in jobs if j not in early and j.rule not in ("evolve", "reproduce_paper")]
    assert late and all(j.priority < evolutions[0] for j in late)
