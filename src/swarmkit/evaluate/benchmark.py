"""Benchmarks of policies by simulation (paper Figs. 7 and 8).

A benchmark runs one or more policies with a fixed swarm size in the benchmark arena and keeps, per run, the
whole F_g(t) curve (its last point is F_g(T), the box plots' value). Seeds follow the seeding contract with
the dataset name ``benchmark/<series>``, so the PR-based, random and evolved series draw independent runs,
and a series' runs do not depend on how many other series exist.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
from tqdm.auto import tqdm

from swarmkit.cases.base import CaseStudy
from swarmkit.errors import SwarmkitError
from swarmkit.sim.plan import BATCH_RUNS, ArenaSource, plan, random_policy

PathLike = str | os.PathLike[str]

#: Schema of a benchmark table: one row per (run, logged time).
BENCHMARK_SCHEMA = pa.schema(
    [
        pa.field("series", pa.string(), metadata={"description": "name of the policy series"}),
        pa.field("policy", pa.int32(), metadata={"description": "index of the policy within the series"}),
        pa.field("run", pa.int32(), metadata={"description": "run index within the series"}),
        pa.field("n_robots", pa.int16(), metadata={"description": "swarm size"}),
        pa.field("time", pa.float32(), metadata={"unit": "s"}),
        pa.field("fitness", pa.float64(), metadata={"description": "global fitness F_g(t)"}),
    ],
    metadata={"swarmkit.table": "benchmark", "swarmkit.schema_version": "1"},
)


def benchmark_policies(
    case: CaseStudy,
    policies: Sequence[np.ndarray],
    *,
    runs_per_policy: int,
    n_robots: int,
    duration: float,
    root_seed: int,
    series: str,
    arena: str = "square20",
    progress: bool = True,
    engine: str = "numba",
    processes: int | None = None,
    on_progress: Callable[[int, int], None] | None = None,
) -> pd.DataFrame:
    """Simulate every policy ``runs_per_policy`` times; one row per (run, logged time).

    Run ``j`` of the series (policy ``j // runs_per_policy``) uses the seed
    ``run_seed(root_seed, case, "benchmark/<series>", j)``, whichever the ``engine`` (``numba`` or
    ``pymunk``, :func:`swarmkit.sim.simulate`; ``processes`` is the pymunk engine's worker count): a series
    under both engines starts from the same spawns, so the engines are compared run by run.
    ``on_progress`` is called with (runs done, runs in all) before the first batch and after each one.
    """
    from swarmkit.sim import check_engine, simulate
    from swarmkit.sim.fitness import simulate_fitness

    check_engine(engine)

    if runs_per_policy < 1:
        raise SwarmkitError(f"runs per policy must be >= 1, got {runs_per_policy}")
    if n_robots < 1:
        raise SwarmkitError(f"swarm size must be >= 1, got {n_robots}")
    if duration <= 0:
        raise SwarmkitError(f"duration must be > 0 s, got {duration}")
    if not policies:
        raise SwarmkitError("no policy to benchmark")
    dataset = f"benchmark/{series}"
    total = len(policies) * runs_per_policy
    frames = []
    arenas = ArenaSource(arena)
    bar = tqdm(total=total, desc=f"benchmark {case.name} {series}", unit="run", disable=not progress)
    if on_progress is not None:
        on_progress(0, total)
    for start in range(0, total, BATCH_RUNS):
        indices = range(start, min(start + BATCH_RUNS, total))
        specs = plan(
            case,
            root_seed=root_seed,
            dataset=dataset,
            run_ids=indices,
            robots=(n_robots, n_robots),
            arenas=arenas,
            policy=lambda j: policies[j // runs_per_policy],
        )
        if engine == "numba":  # F_g(t) only: no per-robot log (the same values, less time and memory)
            result = simulate_fitness(case, specs, duration, fitness_log=True)
        else:
            result = simulate(case, specs, duration, engine=engine, processes=processes)
        n_samples = result.log_time.size
        idx = np.asarray(indices, dtype=np.int32)
        frames.append(
            pd.DataFrame(
                {
                    "series": series,
                    "policy": np.repeat(idx // runs_per_policy, n_samples),
                    "run": np.repeat(idx, n_samples),
                    "n_robots": np.int16(n_robots),
                    "time": np.tile(result.log_time.astype(np.float32), idx.size),
                    "fitness": result.log_fitness.reshape(-1),
                }
            )
        )
        bar.update(idx.size)
        if on_progress is not None:
            on_progress(start + idx.size, total)
    bar.close()
    return pd.concat(frames, ignore_index=True)


def random_policies(case: CaseStudy, n: int, root_seed: int) -> list[np.ndarray]:
    """``n`` random policies drawn as the training data's (one seed stream per policy index)."""
    return [random_policy(case, root_seed, "benchmark/random-policies", j) for j in range(n)]


def final_fitness(table: pd.DataFrame) -> pd.DataFrame:
    """F_g(T) per run: the last logged time of each (series, run)."""
    last = table.sort_values("time").groupby(["series", "run"], sort=True).tail(1)
    return last.sort_values(["series", "run"]).reset_index(drop=True)


def write_benchmark(path: PathLike, table: pd.DataFrame, *, config: dict | None = None) -> Path:
    """Write a benchmark table atomically (schema checked)."""
    import json

    import pyarrow.parquet as pq

    from swarmkit.atomic import atomic_path

    try:
        tbl = pa.Table.from_pandas(table, schema=BENCHMARK_SCHEMA, preserve_index=False)
    except (pa.ArrowInvalid, pa.ArrowTypeError, KeyError) as exc:
        raise SwarmkitError(f"benchmark table does not fit its schema: {exc}") from None
    meta = dict(tbl.schema.metadata or {})
    meta[b"swarmkit.config"] = json.dumps(config or {}, sort_keys=True).encode()
    tbl = tbl.replace_schema_metadata(meta)
    with atomic_path(path) as tmp:
        pq.write_table(tbl, tmp, compression="zstd")
    return Path(path)


def read_benchmark(path: PathLike) -> pd.DataFrame:
    """Read a benchmark table, checking that it is one."""
    import pyarrow.parquet as pq

    path = Path(path)
    if not path.is_file():
        raise SwarmkitError(f"{path}: no such benchmark file")
    try:
        schema = pq.read_schema(path)
    except (pa.ArrowInvalid, OSError) as exc:
        raise SwarmkitError(f"{path}: not a Parquet file ({exc})") from None
    if (schema.metadata or {}).get(b"swarmkit.table") != b"benchmark":
        raise SwarmkitError(f"{path}: not a swarmkit benchmark table")
    missing = [f.name for f in BENCHMARK_SCHEMA if f.name not in schema.names]
    if missing:
        raise SwarmkitError(f"{path}: benchmark table lacks column(s) {', '.join(missing)}")
    return pq.read_table(path).to_pandas()
