"""Shared test helpers: minimal datasets (runs, log, transitions) written with the real table writer.

Why here: two test modules wrote datasets and transition tables with helpers of the same names and different
signatures. These are the one version; the tables go through :func:`swarmkit.data.io.write_table`, so their
schemas are the pipeline's.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

TRANSITION_COLUMNS = ["run_id", "from_state", "to_state", "action", "count"]


def transitions_table(rows: Iterable[tuple[int, int, int, int, int]]) -> pd.DataFrame:
    """A transitions table from ``(run_id, from_state, to_state, action, count)`` rows (-1: environment)."""
    return pd.DataFrame(list(rows), columns=TRANSITION_COLUMNS)


def transitions_from_counts(counts: np.ndarray) -> pd.DataFrame:
    """The transitions table of count arrays ``(n_runs, M + 1, N, N)`` (the environment's at index M)."""
    r, a, i, j = np.nonzero(counts)
    m1 = counts.shape[1]
    return pd.DataFrame(
        {
            "run_id": r.astype(np.int32),
            "from_state": i.astype(np.int16),
            "to_state": j.astype(np.int16),
            "action": np.where(a == m1 - 1, -1, a).astype(np.int8),
            "count": counts[r, a, i, j].astype(np.int32),
        }
    )


def write_tables(
    folder: Path,
    *,
    runs: Any,
    log: Any,
    transitions: Any,
    config: Mapping[str, Any],
) -> Path:
    """Write the three tables of a dataset into ``folder`` (created), each with ``config`` as its metadata."""
    from swarmkit.data.io import write_table

    folder.mkdir(parents=True, exist_ok=True)
    write_table(folder / "runs.parquet", "runs", runs, config=dict(config))
    write_table(folder / "log.parquet", "log", log, config=dict(config))
    write_table(folder / "transitions.parquet", "transitions", transitions, config=dict(config))
    return folder


def counts_dataset(folder: Path, case: str, counts: np.ndarray) -> Path:
    """A minimal dataset of ``case`` whose transitions are ``counts`` (n_runs, M+1, N, N)."""
    from swarmkit.cases import get_case

    study = get_case(case)
    n_runs = counts.shape[0]
    runs = pd.DataFrame(
        {
            "run_id": np.arange(n_runs, dtype=np.int32),
            "case": case,
            "dataset": "train",
            "root_seed": 0,
            "n_robots": 3,
            "arena": "square20",
            "duration": 10.0,
            "policy_source": "random",
            "policy": [list(np.full(study.n_states * study.n_actions, 0.5)) for _ in range(n_runs)],
            "fitness": 1.0,
        }
    )
    log = pd.DataFrame(
        {
            "run_id": np.arange(n_runs, dtype=np.int32),
            "time": 0.5,
            "robot": 0,
            "x": 0.0,
            "y": 0.0,
            "heading": 0.0,
            "state": 0,
            "fitness": 1.0,
        }
    )
    config = {"case": case, "dataset": "train"}
    transitions = transitions_from_counts(counts)
    return write_tables(folder, runs=runs, log=log, transitions=transitions, config=config)
