"""Step ``online``: one online-learning experiment (one case, one variant) from S_des to its result files.

Inputs: the case's desired states (``results/<case>/desired.json``, from Model 1: "the robots only need to
estimate Model 2"). Outputs:

- a Parquet table, one row per (run, logged time): ``case``, ``variant``, ``run``, ``time`` [s],
  ``fitness`` (F_g(t)); schema :func:`online_schema`, metadata ``swarmkit.table = online`` and the settings;
- an NPZ file with what the robots ended with: ``policies`` (runs, robots, N, M), ``counts`` (runs, K, M + 1,
  N, N; K = robots for local models, 1 for the shared one), the optimisation rounds (``opt_time``,
  ``n_optimised``, ``fpr_before``, ``fpr_after``), ``time``, ``fitness``, ``desired`` and ``settings``
  (JSON).
"""

from __future__ import annotations

import functools
import json
import os
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from swarmkit.cases.base import CaseStudy
from swarmkit.errors import SwarmkitError
from swarmkit.steps.base import setting

if TYPE_CHECKING:  # pandas and pyarrow load when a table is written or read, not for --help
    import pandas as pd
    import pyarrow as pa

TABLE = "online"


@functools.cache
def online_schema() -> pa.Schema:
    """The online-learning table's Arrow schema."""
    import pyarrow as pa

    return pa.schema(
        [
            pa.field("case", pa.string(), nullable=False, metadata={"description": "case-study name"}),
            pa.field(
                "variant", pa.string(), nullable=False, metadata={"description": "'local' or 'shared' model"}
            ),
            pa.field("run", pa.int32(), nullable=False, metadata={"description": "run index (0-based)"}),
            pa.field(
                "time", pa.float32(), nullable=False, metadata={"description": "simulated time", "unit": "s"}
            ),
            pa.field(
                "fitness", pa.float64(), nullable=False, metadata={"description": "global fitness F_g(t)"}
            ),
        ]
    )


@dataclass(frozen=True)
class Settings:
    """Settings of one online-learning experiment (the variant comes from the rule's wildcard)."""

    variant: str = setting(
        "local", "local (one model per robot) or shared (one per swarm)", choices=("local", "shared")
    )
    runs: int = setting(10, "independent runs", config="online.runs")
    robots: int = setting(30, "robots per run", config="online.robots")
    duration: float = setting(200.0, "simulated time per run [s]", config="online.duration")
    arena: str = setting("square20", "arena", config="online.arena", choices=("square20", "square10"))
    iterations: int = setting(
        10,
        "Nelder-Mead iterations per optimisation (the original's ITER_MAX)",
        config="online.nelder_mead.iterations",
    )
    xatol: float = setting(
        1e-8, "Nelder-Mead: stop when the simplex is this small", config="online.nelder_mead.xatol"
    )
    fatol: float = setting(
        1e-8, "Nelder-Mead: ... and its values differ by at most this", config="online.nelder_mead.fatol"
    )
    seed: int = setting(0, "root seed", config="root_seed")
    threads: int | None = setting(None, "numba threads (default: all cores)")


@dataclass(frozen=True)
class Outputs:
    table: Path
    npz: Path


def run(settings: Settings, case: CaseStudy, desired: str | os.PathLike[str], outputs: Outputs) -> Any:
    """Run the experiment and write its table and NPZ file; returns the :class:`OnlineResult`."""
    from swarmkit.online import run_online
    from swarmkit.optimize.pagerank import read_desired
    from swarmkit.seeding import rng, step_seed
    from swarmkit.sim.arenas import make_arena
    from swarmkit.sim.threads import set_threads

    set_threads(settings.threads)
    des = read_desired(desired, case.name)
    arena = make_arena(settings.arena, rng(step_seed(settings.seed, case.name, "online-arena")))
    result = run_online(
        case,
        settings.variant,
        des,
        arena=arena,
        n_runs=settings.runs,
        n_robots=settings.robots,
        duration=settings.duration,
        root_seed=settings.seed,
        iterations=settings.iterations,
        xatol=settings.xatol,
        fatol=settings.fatol,
    )
    meta = {**{k: v for k, v in asdict(settings).items() if k != "threads"}, "case": case.name}
    meta["params"] = dict(case.params)
    meta["desired"] = list(des)
    write_table(outputs.table, fitness_frame(result), meta)
    write_npz(outputs.npz, result, meta)
    return result


def fitness_frame(result: Any) -> pd.DataFrame:
    """One row per (run, logged time) of an :class:`~swarmkit.online.OnlineResult`."""
    import pandas as pd

    n_runs, n_t = result.fitness.shape
    return pd.DataFrame(
        {
            "case": result.case,
            "variant": result.variant,
            "run": np.repeat(np.arange(n_runs, dtype=np.int32), n_t),
            "time": np.tile(result.time.astype(np.float32), n_runs),
            "fitness": result.fitness.reshape(-1),
        }
    )


def write_table(path: str | os.PathLike[str], frame: pd.DataFrame, meta: dict[str, Any]) -> Path:
    import pyarrow as pa
    import pyarrow.parquet as pq

    from swarmkit.data.io import atomic_path

    table = pa.Table.from_pandas(frame, schema=online_schema(), preserve_index=False)
    table = table.replace_schema_metadata(
        {b"swarmkit.table": TABLE.encode(), b"swarmkit.config": json.dumps(meta, sort_keys=True).encode()}
    )
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp, compression="zstd")
    return Path(path)


def read_table(path: str | os.PathLike[str]) -> pd.DataFrame:
    """An online table, checked to be one."""
    import pyarrow.parquet as pq

    p = Path(path)
    if not p.is_file():
        raise SwarmkitError(f"{p}: no such online-learning table")
    meta = pq.read_schema(p).metadata or {}
    if meta.get(b"swarmkit.table") != TABLE.encode():
        raise SwarmkitError(f"{p}: not a swarmkit online-learning table (swarmkit.table != 'online')")
    return pq.read_table(p).to_pandas()


def write_npz(path: str | os.PathLike[str], result: Any, meta: dict[str, Any]) -> Path:
    arrays = {
        "policies": result.policies,
        "counts": result.counts,
        "time": result.time,
        "fitness": result.fitness,
        "opt_time": result.opt_time,
        "n_optimised": result.n_optimised,
        "fpr_before": result.fpr_before,
        "fpr_after": result.fpr_after,
        "desired": np.asarray(meta["desired"], dtype=np.int64),
        "settings": np.asarray(json.dumps(meta, sort_keys=True)),
    }
    from swarmkit.data.io import atomic_path

    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        np.savez_compressed(fh, **arrays)
    return Path(path)


def claim_values(case_dir: str | os.PathLike[str], window: float = 50.0) -> dict[str, np.ndarray]:
    """Per variant found in ``<case_dir>/online/``: each run's mean F_g over the first and the last
    ``window`` seconds, as ``{"<variant> first": values, "<variant> last": values}`` (the paper's claim that
    F_g rises as the models fill; read by the reproduction report)."""
    out: dict[str, np.ndarray] = {}
    for variant in ("local", "shared"):
        path = Path(case_dir) / "online" / f"{variant}.parquet"
        if not path.is_file():
            continue
        df = read_table(path)
        if df.empty:
            continue
        t = df["time"].to_numpy(float)
        first = df[t <= window].groupby("run")["fitness"].mean()
        last = df[t > t.max() - window].groupby("run")["fitness"].mean()
        out[f"{variant} first"] = first.to_numpy()
        out[f"{variant} last"] = last.to_numpy()
    return out
