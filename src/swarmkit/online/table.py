"""The online-learning experiment's files: its F_g(t) table (Parquet) and what the robots ended with (NPZ).

- the table, one row per (run, logged time): ``case``, ``method``, ``variant``, ``run``, ``time`` [s],
  ``fitness`` (F_g(t)); schema :func:`online_schema`, metadata ``swarmkit.table = online`` and the settings;
- the NPZ file: ``policies`` (runs, robots, N, M), ``counts`` (runs, K, M + 1, N, N; K = robots for local
  models, 1 for the shared one), the optimisation rounds (``opt_time``, ``n_optimised``, ``fpr_before``,
  ``fpr_after``, ``n_pinned``), ``time``, ``fitness``, ``desired`` and ``settings`` (JSON).

Written by the ``online`` step (:mod:`swarmkit.steps.online`), read by Fig. 12 and the reproduction report.
"""

from __future__ import annotations

import functools
import json
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from swarmkit.errors import SwarmkitError

if TYPE_CHECKING:  # pandas and pyarrow load when a table is written or read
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
                "method",
                pa.string(),
                nullable=False,
                metadata={"description": "'exact' or 'nelder-mead': the robots' optimiser"},
            ),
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


def fitness_frame(result: Any) -> pd.DataFrame:
    """One row per (run, logged time) of an :class:`~swarmkit.online.OnlineResult`."""
    import pandas as pd

    n_runs, n_t = result.fitness.shape
    return pd.DataFrame(
        {
            "case": result.case,
            "method": result.method,
            "variant": result.variant,
            "run": np.repeat(np.arange(n_runs, dtype=np.int32), n_t),
            "time": np.tile(result.time.astype(np.float32), n_runs),
            "fitness": result.fitness.reshape(-1),
        }
    )


def write_table(path: str | os.PathLike[str], frame: pd.DataFrame, meta: dict[str, Any]) -> Path:
    import pyarrow as pa
    import pyarrow.parquet as pq

    from swarmkit.atomic import atomic_path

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
        "n_pinned": result.n_pinned,
        "desired": np.asarray(meta["desired"], dtype=np.int64),
        "settings": np.asarray(json.dumps(meta, sort_keys=True)),
    }
    from swarmkit.atomic import atomic_path

    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        np.savez_compressed(fh, **arrays)
    return Path(path)


def claim_values(
    case_dir: str | os.PathLike[str],
    methods: tuple[str, ...] = ("exact", "nelder-mead"),
    window: float = 50.0,
) -> dict[str, np.ndarray]:
    """Per method and variant found in ``<case_dir>/online/<method>/``: each run's mean F_g over the first
    and the last ``window`` seconds, as ``{"<method> <variant> first": values, "<method> <variant> last":
    values}`` (the paper's claim that F_g rises as the models fill; read by the reproduction report)."""
    out: dict[str, np.ndarray] = {}
    for method in methods:
        for variant in ("local", "shared"):
            path = Path(case_dir) / "online" / method / f"{variant}.parquet"
            if not path.is_file():
                continue
            df = read_table(path)
            if df.empty:
                continue
            t = df["time"].to_numpy(float)
            first = df[t <= window].groupby("run")["fitness"].mean()
            last = df[t > t.max() - window].groupby("run")["fitness"].mean()
            out[f"{method} {variant} first"] = first.to_numpy()
            out[f"{method} {variant} last"] = last.to_numpy()
    return out
