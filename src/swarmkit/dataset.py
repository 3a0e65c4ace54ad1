"""Simulated datasets: plan the runs from the seeding contract, simulate them in batches, write three tables.

A dataset (``train``, ``vs1``...) of one case is ``n_runs`` runs. Everything random about run ``i`` comes from
``run_seed(root_seed, case, dataset, i)`` (:mod:`swarmkit.seeding`): its swarm size (stream ``swarm_size``,
U{lo..hi}), its random policy (stream ``policy``, :meth:`CaseStudy.random_policy`), its arena (stream
``arena``; a new random arena per run for ``"random"``), and, inside the engine, its spawn and its dynamics.
So a run's result does not depend on batching or sharding, and a dataset simulated as k shards and combined
(:func:`combine_datasets`) is byte-identical to one simulated by a single job.

Runs are simulated a batch at a time (memory stays bounded) and streamed into the tables
(:class:`swarmkit.data.TableWriter`); the three files are moved into place only when all are complete.
"""

from __future__ import annotations

import contextlib
import math
import os
import re
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa

from swarmkit import seeding
from swarmkit.cases import CaseStudy, get_case
from swarmkit.data.io import TABLE_FILES, TableWriter, atomic_path, conform, iter_table, table_info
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


@contextlib.contextmanager
def _dataset_writers(
    out: Path, config: Mapping[str, Any], shard: tuple[int, int] | None
) -> Iterator[dict[str, TableWriter]]:
    """Writers of the three tables on temporary files; all three are moved into place only on success."""
    with contextlib.ExitStack() as stack:
        # Temporary paths first, writers second: on exit every writer is closed (footer written) before
        # the first file is moved into place, so a failure while finishing leaves no table behind.
        tmps = {name: stack.enter_context(atomic_path(out / fname)) for name, fname in TABLE_FILES.items()}
        writers = {
            name: stack.enter_context(TableWriter(tmp, name, config=config, shard=shard))
            for name, tmp in tmps.items()
        }
        yield writers


def _set_threads(threads: int | None) -> contextlib.AbstractContextManager[None]:
    """Limit numba's worker threads for the engine's prange loops (restored afterwards)."""
    if threads is None:
        return contextlib.nullcontext()
    import numba

    @contextlib.contextmanager
    def limit() -> Iterator[None]:
        before = numba.get_num_threads()
        numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
        try:
            yield
        finally:
            numba.set_num_threads(before)

    return limit()


def simulate_dataset(
    case: str | CaseStudy,
    *,
    dataset: str,
    n_runs: int = 500,
    robots: tuple[int, int] | None = None,
    arena: str = "square20",
    duration: float | None = None,
    policy: str | os.PathLike[str] = "random",
    root_seed: int = 0,
    shard: tuple[int, int] | None = None,
    out: str | os.PathLike[str],
    threads: int | None = None,
    progress: bool = True,
    batch_runs: int | None = None,
    engine: str = "numba",
) -> Path:
    """Simulate a dataset (or one shard of it) and write runs/log/transitions.parquet into ``out``.

    Args:
        case: a case name or a CaseStudy (its ``params`` are recorded in the config).
        dataset: the dataset's name (part of every run's seed).
        n_runs: runs in the whole dataset (also when writing one shard).
        robots: swarm sizes U{lo..hi}; default 1..case.train_max_robots.
        arena: ``square20``, ``square10``, ``random`` (a new arena per run) or a wall file.
        duration: simulated time T [s]; default case.duration.
        policy: ``"random"`` (a random policy per run, as the original's data generation) or a policy file
            used by every run.
        root_seed: the root of every run's seed.
        shard: ``(i, k)``: write only shard i of k (run indices :func:`shard_range`); None: the whole set.
        out: the folder to write (created if needed).
        threads: numba worker threads for the engine (None: numba's default); with ``engine="pymunk"``
            the number of worker processes (None: one per CPU).
        progress: a tqdm progress bar over runs on stderr.
        batch_runs: runs per engine call (default :data:`BATCH_RUNS`; bounded memory; never changes the
            result).
        engine: ``"numba"`` (the batched engine) or ``"pymunk"`` (rigid discs, :mod:`swarmkit.sim.rigid`);
            recorded in the config (as ``engine``) only when it is not the default, so that numba datasets
            are the same files as before the choice existed.

    Every argument is checked before anything is written; on any error no table file is left in ``out``.
    """
    from swarmkit.policy import read_policy

    study = get_case(case) if isinstance(case, str) else case
    duration = float(study.duration if duration is None else duration)
    lo, hi = (1, study.train_max_robots) if robots is None else (int(robots[0]), int(robots[1]))
    _validate(study, dataset, n_runs, (lo, hi), duration, root_seed, shard)
    batch_runs = int(batch_runs or BATCH_RUNS)
    if threads is not None and (isinstance(threads, bool) or not isinstance(threads, int) or threads < 1):
        raise SwarmkitError(f"threads {threads!r}: expected an integer >= 1")
    from swarmkit.sim import check_engine

    check_engine(engine)
    policy_source = str(policy)
    fixed_policy = None if policy_source == "random" else read_policy(policy, study).matrix
    run_ids = shard_range(n_runs, *shard) if shard is not None else range(n_runs)
    arenas = ArenaSource(str(arena))
    # Build (and so validate) the arena of the first run now, before any file is created.
    first = run_ids[0] if len(run_ids) else 0
    arenas.get(
        seeding.rng(seeding.run_streams(seeding.run_seed(root_seed, study.name, dataset, first))["arena"])
    )
    out_dir = Path(out)
    if out_dir.exists() and not out_dir.is_dir():
        raise SwarmkitError(
            f"output {out_dir}: exists and is not a folder; expected a folder for the dataset"
        )
    config = {
        "case": study.name,
        "params": dict(study.params),
        "dataset": dataset,
        "n_runs": int(n_runs),
        "robots": [lo, hi],
        "arena": str(arena),
        "duration": duration,
        "policy": policy_source,
        "root_seed": int(root_seed),
    }
    if engine != "numba":
        config["engine"] = engine
    from tqdm import tqdm

    from swarmkit.sim import simulate

    with (
        _set_threads(threads if engine == "numba" else None),
        _dataset_writers(out_dir, config, shard) as writers,
        tqdm(
            total=len(run_ids),
            desc=f"{study.name}/{dataset}",
            unit="run",
            disable=not progress,
        ) as bar,
    ):
        for start in range(0, len(run_ids), batch_runs):
            ids = run_ids[start : start + batch_runs]
            planned = plan_runs(
                study,
                dataset=dataset,
                run_ids=ids,
                robots=(lo, hi),
                arena=str(arena),
                policy=fixed_policy,
                root_seed=int(root_seed),
                arenas=arenas,
            )
            result = simulate(
                study, [p.spec for p in planned], duration, engine=engine, processes=threads
            )
            tables = result_tables(
                result,
                planned,
                case=study.name,
                dataset=dataset,
                root_seed=int(root_seed),
                policy_source=policy_source,
                duration=duration,
            )
            for name, tbl in tables.items():
                writers[name].write(tbl)
            bar.update(len(ids))
    return out_dir


def combine_datasets(out: str | os.PathLike[str], shard_folders: Sequence[str | os.PathLike[str]]) -> Path:
    """Concatenate the shards of one dataset into ``out``: byte-identical to a single job's dataset.

    Checks that every folder is a shard of the same dataset (same producing config and shard count), that no
    shard is given twice and that together they cover every run index exactly once. Streams row groups, so
    memory stays bounded.
    """
    if not shard_folders:
        raise SwarmkitError("combine: no shard folders given; expected the folders of every shard")
    shards: list[tuple[Path, dict[str, Any], tuple[int, int]]] = []
    for folder in map(Path, shard_folders):
        if not folder.is_dir():
            raise SwarmkitError(f"{folder}: no such shard folder")
        per_table = {name: table_info(folder / fname, name) for name, fname in TABLE_FILES.items()}
        runs = per_table["runs"]
        for info in per_table.values():
            if info.config != runs.config or info.shard != runs.shard:
                raise SwarmkitError(f"{info.path}: written by a different job than {runs.path}")
        if runs.shard is None:
            raise SwarmkitError(f"{folder}: holds a whole dataset, not a shard (no swarmkit.shard metadata)")
        shards.append((folder, runs.config, runs.shard))
    first_folder, config, (_, count) = shards[0]
    by_index: dict[int, Path] = {}
    for folder, cfg, (i, k) in shards:
        if cfg != config:
            raise SwarmkitError(
                f"{folder}: a shard of a different dataset than {first_folder} (its swarmkit.config differs)"
            )
        if k != count:
            raise SwarmkitError(f"{folder}: shard of {k} shards; {first_folder} is one of {count}")
        if i in by_index:
            raise SwarmkitError(f"{folder}: shard {i}/{count} given twice (also {by_index[i]})")
        by_index[i] = folder
    missing = sorted(set(range(count)) - set(by_index))
    if missing:
        raise SwarmkitError(
            f"combine: shard(s) {', '.join(f'{i}/{count}' for i in missing)} missing; expected all {count}"
        )
    if not isinstance(config.get("n_runs"), int):
        raise SwarmkitError(
            f"{first_folder}: its swarmkit.config has no n_runs; expected shards from 'simulate'"
        )
    n_runs = config["n_runs"]
    ordered = [by_index[i] for i in range(count)]
    blocks = [shard_range(n_runs, i, count) for i in range(count)]
    for i, folder in enumerate(ordered):
        ids = [t.column("run_id").to_numpy() for t in iter_table(folder / TABLE_FILES["runs"], "runs")]
        got = np.concatenate(ids) if ids else np.zeros(0, dtype=np.int32)
        if not np.array_equal(got, np.arange(blocks[i].start, blocks[i].stop)):
            raise SwarmkitError(
                f"{folder}: its runs table does not hold exactly run ids "
                f"{blocks[i].start}..{blocks[i].stop - 1}, shard {i}/{count} of {n_runs} runs"
            )
    out_dir = Path(out)
    with _dataset_writers(out_dir, config, None) as writers:
        for name, fname in TABLE_FILES.items():
            for i, folder in enumerate(ordered):
                for tbl in iter_table(folder / fname, name):
                    ids = tbl.column("run_id").to_numpy()
                    if len(ids) and (ids.min() < blocks[i].start or ids.max() >= blocks[i].stop):
                        raise SwarmkitError(f"{folder / fname}: run ids outside shard {i}/{count}'s runs")
                    writers[name].write(tbl)
    return out_dir


__all__ = [
    "BATCH_RUNS",
    "PlannedRun",
    "combine_datasets",
    "parse_robots",
    "parse_shard",
    "plan_runs",
    "result_tables",
    "shard_range",
    "simulate_dataset",
]
