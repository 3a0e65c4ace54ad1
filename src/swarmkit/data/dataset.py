"""Simulated datasets: plan the runs from the seeding contract, simulate them in batches, write three tables.

A dataset (``train``, ``vs1``...) of one case is ``n_runs`` runs. Everything random about run ``i`` comes from
``run_seed(root_seed, case, dataset, i)`` (:mod:`swarmkit.seeding`): its swarm size (stream ``swarm_size``,
U{lo..hi}), its random policy (stream ``policy``, :meth:`CaseStudy.random_policy`), its arena (stream
``arena``; a new random arena per run for ``"random"``), and, inside the engine, its spawn and its dynamics.
So a run's result does not depend on batching or sharding, and a dataset simulated as k shards and combined
(:func:`swarmkit.steps.simulate.combine_datasets`) is byte-identical to one simulated by a single job.

Runs are simulated a batch at a time (memory stays bounded) and streamed into the tables
(:class:`swarmkit.data.TableWriter`); the three files are moved into place only when all are complete.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pyarrow as pa

from swarmkit.cases import CaseStudy
from swarmkit.data.io import conform
from swarmkit.errors import SwarmkitError
from swarmkit.sim.plan import BATCH_RUNS, ArenaSource, parse_robots, plan

#: The largest swarm a dataset can record (robot and n_robots are int16 columns).
MAX_ROBOTS = np.iinfo(np.int16).max
_DATASET_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")


def parse_shard(text: str) -> tuple[int, int]:
    """``"0/4"`` -> (0, 4): shard i of k, 0-based. A SwarmkitError for anything else."""
    m = re.fullmatch(r"\s*(\d+)\s*/\s*(\d+)\s*", str(text))
    if not m:
        raise SwarmkitError(f"--shard {text!r}: expected I/K, shard I (0-based) of K (e.g. 0/4)")
    return int(m.group(1)), int(m.group(2))


def shard_range(n_runs: int, index: int, count: int) -> range:
    """The run indices of shard ``index`` of ``count``: the contiguous block [i*n//k, (i+1)*n//k)."""
    return range(index * n_runs // count, (index + 1) * n_runs // count)


@dataclass(frozen=True)
class PlannedRun:
    """One run of a dataset, fully determined by the seeding contract (before simulation)."""

    run_id: int
    spec: Any  # swarmkit.sim.engine.RunSpec
    arena: str  # the arena spec as recorded in the runs table


def _validate(
    case: CaseStudy,
    dataset: str,
    n_runs: int,
    robots: tuple[int, int],
    duration: float,
    root_seed: int,
    shard: tuple[int, int] | None,
) -> None:
    if not isinstance(dataset, str) or not _DATASET_NAME.match(dataset):
        raise SwarmkitError(
            f"dataset name {dataset!r}: expected letters, digits, '_', '-' or '.' (e.g. train)"
        )
    if isinstance(n_runs, bool) or not isinstance(n_runs, int | np.integer) or n_runs < 1:
        raise SwarmkitError(f"number of runs {n_runs!r}: expected an integer >= 1")
    lo, hi = robots
    if lo < 1:
        raise SwarmkitError(f"swarm size {lo}: expected at least 1 robot")
    if hi < lo:
        raise SwarmkitError(f"swarm sizes {lo}-{hi}: expected LO <= HI")
    if hi > MAX_ROBOTS:
        raise SwarmkitError(f"swarm size {hi}: expected at most {MAX_ROBOTS} robots")
    if not isinstance(duration, int | float) or not math.isfinite(duration) or duration <= 0:
        raise SwarmkitError(f"duration {duration!r}: expected a positive number of seconds")
    if isinstance(root_seed, bool) or not isinstance(root_seed, int | np.integer) or root_seed < 0:
        raise SwarmkitError(f"seed {root_seed!r}: expected a non-negative integer")
    if shard is not None:
        i, k = shard
        if k < 1 or not 0 <= i < k:
            raise SwarmkitError(f"shard {i}/{k}: expected I/K with K >= 1 and 0 <= I < K")


def plan_runs(
    case: CaseStudy,
    *,
    dataset: str,
    run_ids: Sequence[int],
    robots: tuple[int, int],
    arena: str,
    policy: np.ndarray | None,
    root_seed: int,
    arenas: ArenaSource | None = None,
) -> list[PlannedRun]:
    """The runs of a dataset (``policy=None``: a random policy per run), by :func:`swarmkit.sim.plan.plan`."""
    specs = plan(
        case,
        root_seed=root_seed,
        dataset=dataset,
        run_ids=run_ids,
        robots=robots,
        arenas=arenas or ArenaSource(arena),
        policy=policy,
    )
    return [PlannedRun(int(i), spec, arena) for i, spec in zip(run_ids, specs, strict=True)]


def result_tables(
    result: Any,
    planned: Sequence[PlannedRun],
    *,
    case: str,
    dataset: str,
    root_seed: int,
    policy_source: str,
    duration: float | None = None,
) -> dict[str, pa.Table]:
    """The runs, log and transitions rows of one simulated batch (a BatchResult), conformed to the schemas.

    Log rows come in (run, time, robot) order and only for the run's real robots (not the padding);
    transitions are the non-zero counts in (run, action with the environment last, from, to) order.
    ``duration`` is the runs' T (default: the result's).
    """
    n_runs = len(planned)
    run_ids = np.array([p.run_id for p in planned], dtype=np.int32)
    n_robots = np.asarray(result.n_robots, dtype=np.int64)
    if len(n_robots) != n_runs:
        raise ValueError(f"result has {len(n_robots)} runs; {n_runs} were planned")
    runs = pa.table(
        {
            "run_id": run_ids,
            "case": pa.array([case] * n_runs, pa.string()),
            "dataset": pa.array([dataset] * n_runs, pa.string()),
            "root_seed": np.full(n_runs, root_seed, dtype=np.int64),
            "n_robots": n_robots.astype(np.int16),
            "arena": pa.array([p.arena for p in planned], pa.string()),
            "duration": np.full(n_runs, result.duration if duration is None else duration, dtype=np.float32),
            "policy_source": pa.array([policy_source] * n_runs, pa.string()),
            "policy": pa.array(
                [np.asarray(p.spec.policy, dtype=np.float64).ravel() for p in planned],
                pa.list_(pa.float64()),
            ),
            "fitness": np.asarray(result.fitness, dtype=np.float64),
        }
    )

    state = np.asarray(result.log_state)
    _, n_samples, max_robots = state.shape if state.ndim == 3 else (n_runs, 0, 0)
    mask = np.arange(max_robots)[None, None, :] < n_robots[:, None, None]
    mask = np.broadcast_to(mask, (n_runs, n_samples, max_robots))
    shape = (n_runs, n_samples, max_robots)
    log = pa.table(
        {
            "run_id": np.broadcast_to(run_ids[:, None, None], shape)[mask],
            "time": np.broadcast_to(np.asarray(result.log_time, np.float32)[None, :, None], shape)[mask],
            "robot": np.broadcast_to(np.arange(max_robots, dtype=np.int16)[None, None, :], shape)[mask],
            "x": np.asarray(result.log_x, dtype=np.float32)[mask],
            "y": np.asarray(result.log_y, dtype=np.float32)[mask],
            "heading": np.asarray(result.log_heading, dtype=np.float32)[mask],
            "state": state.astype(np.int8, copy=False)[mask],
            "fitness": np.broadcast_to(np.asarray(result.log_fitness, np.float64)[:, :, None], shape)[mask],
        }
    )

    counts = np.asarray(result.counts)
    n_act = counts.shape[1] - 1
    r, a, f, t = np.nonzero(counts)
    transitions = pa.table(
        {
            "run_id": run_ids[r],
            "from_state": f.astype(np.int16),
            "to_state": t.astype(np.int16),
            "action": np.where(a == n_act, -1, a).astype(np.int8),
            "count": counts[r, a, f, t].astype(np.int32),
        }
    )
    return {
        "runs": conform("runs", runs),
        "log": conform("log", log),
        "transitions": conform("transitions", transitions),
    }


__all__ = [
    "BATCH_RUNS",
    "PlannedRun",
    "parse_robots",
    "parse_shard",
    "plan_runs",
    "result_tables",
    "shard_range",
]
