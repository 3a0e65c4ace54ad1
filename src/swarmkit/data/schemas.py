"""Explicit pyarrow schemas of the three tables of a dataset (docs/architecture.md, docs/formats.md).

Why explicit: a dataset outlives the code that wrote it, and the framework (Model 1, Model 2) reads it
months later, possibly after a refactoring. Fixing every column's type here (compact integers, float32 for
positions, float64 where precision matters) makes files small and lets the readers reject a file that is
not what they expect with a clear message instead of failing deep inside numpy.

Each field carries a human-readable ``description`` and, where it has one, its ``unit`` in the field
metadata; the schema metadata carries ``swarmkit.schema_version``, ``swarmkit.table`` and
``swarmkit.config`` (the JSON of the options that produced the data, without shard information).
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

import pyarrow as pa

#: Bump when a column is added, removed, renamed or retyped; readers refuse other versions.
SCHEMA_VERSION = 1

#: Schema-metadata keys.
KEY_VERSION = b"swarmkit.schema_version"
KEY_TABLE = b"swarmkit.table"
KEY_CONFIG = b"swarmkit.config"
#: Present only in the files of one shard of a dataset (``{"index": i, "count": k}``); a combined or
#: single-job dataset has none, so the two are byte-identical.
KEY_SHARD = b"swarmkit.shard"


def _field(name: str, type_: pa.DataType, description: str, unit: str | None = None) -> pa.Field:
    meta = {b"description": description.encode()}
    if unit is not None:
        meta[b"unit"] = unit.encode()
    return pa.field(name, type_, nullable=False, metadata=meta)


RUNS = pa.schema(
    [
        _field("run_id", pa.int32(), "global run index within the dataset (0-based)"),
        _field("case", pa.string(), "case-study name (A, B1, B2, C, ...)"),
        _field("dataset", pa.string(), "dataset name (train, vs1, vs2, vs3, benchmark, evolution, ...)"),
        _field("root_seed", pa.int64(), "root seed; run seed = run_seed(root_seed, case, dataset, run_id)"),
        _field("n_robots", pa.int16(), "swarm size", "robots"),
        _field("arena", pa.string(), "arena spec: square20, square10, random, or a wall file's path"),
        _field("duration", pa.float32(), "simulated time T of the run", "s"),
        _field("policy_source", pa.string(), "'random' (drawn per run) or the policy file the runs used"),
        _field(
            "policy",
            pa.list_(pa.field("item", pa.float64(), nullable=False)),
            "the run's policy, row-major (n_states * n_actions)",
        ),
        _field("fitness", pa.float64(), "final global fitness F_g(T)"),
    ]
)

LOG = pa.schema(
    [
        _field("run_id", pa.int32(), "global run index within the dataset"),
        _field("time", pa.float32(), "simulated time of the sample (every 10 steps from 0.5 s)", "s"),
        _field("robot", pa.int16(), "robot index within the run (0-based)"),
        _field("x", pa.float32(), "position x", "m"),
        _field("y", pa.float32(), "position y", "m"),
        _field("heading", pa.float32(), "heading", "rad"),
        _field("state", pa.int8(), "local state of the robot's latest decision; -1 = no state yet"),
        _field("fitness", pa.float64(), "global fitness F_g(t), the same for all robots of a (run, time)"),
    ]
)

TRANSITIONS = pa.schema(
    [
        _field("run_id", pa.int32(), "global run index within the dataset"),
        _field("from_state", pa.int16(), "origin local state"),
        _field("to_state", pa.int16(), "destination local state"),
        _field("action", pa.int8(), "action index that caused the transition; -1 = environment"),
        _field("count", pa.int32(), "number of such transitions in the run (only non-zero counts stored)"),
    ]
)

#: The tables of a dataset, by name (the file is ``<name>.parquet``).
TABLES: dict[str, pa.Schema] = {"runs": RUNS, "log": LOG, "transitions": TRANSITIONS}


def config_json(config: Mapping[str, Any] | None) -> bytes:
    """Canonical JSON of a config (sorted keys, no spaces), so equal configs give equal bytes."""
    return json.dumps(dict(config or {}), sort_keys=True, separators=(",", ":"), allow_nan=False).encode()


def schema_for(
    table: str, config: Mapping[str, Any] | None = None, shard: tuple[int, int] | None = None
) -> pa.Schema:
    """The schema of ``table`` with its schema metadata filled in (config and, for a shard, its position)."""
    if table not in TABLES:
        raise ValueError(f"unknown table {table!r}; expected one of {', '.join(TABLES)}")
    meta = {
        KEY_VERSION: str(SCHEMA_VERSION).encode(),
        KEY_TABLE: table.encode(),
        KEY_CONFIG: config_json(config),
    }
    if shard is not None:
        meta[KEY_SHARD] = config_json({"index": int(shard[0]), "count": int(shard[1])})
    return TABLES[table].with_metadata(meta)


def unit(table: str, column: str) -> str | None:
    """The unit of a column (``None`` if it has none): for labels of plots and reports."""
    meta = TABLES[table].field(column).metadata or {}
    value = meta.get(b"unit")
    return value.decode() if value is not None else None
