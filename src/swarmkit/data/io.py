"""Atomic, deterministic Parquet writers and validating readers for the tables of a dataset.

Why deterministic bytes: a dataset written by one job and the same dataset assembled from k shards must be
byte-identical, so that Snakemake (or a person with ``sha256sum``) can tell that nothing changed. The file's
bytes therefore depend only on the sequence of rows: fixed compression, a fixed number of rows per row group
(independent of how the rows were produced in batches), canonical metadata and no timestamps.

Why atomic: a killed job must never leave a half-written file that a later step takes for a finished one.
Every file is written to a temporary file in the same folder and moved into place with :func:`os.replace`.

Why validating readers: the framework reads datasets long after they were written; a file that is not what
it expects must fail at once with one sentence naming the file and the problem.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from swarmkit.atomic import atomic_path
from swarmkit.data import schemas
from swarmkit.errors import SwarmkitError

#: Rows per Parquet row group. Fixed (not "whatever batch the producer had") so that the bytes of a file
#: depend only on its rows. About 32 MB of log rows; readers stream row group by row group.
ROW_GROUP_ROWS = 1 << 20

#: The columns pandas adds for a DataFrame's index (``to_parquet`` without ``index=False``): ignored.
_PANDAS_INDEX = re.compile(r"__index_level_\d+__")

#: Writer options; every one is fixed so the bytes are reproducible (pyarrow writes no timestamps).
#: Dictionary encoding only for string columns (see :func:`_dictionary_columns`): on the log's float columns
#: it never pays and made writing 3x slower and files 40 % larger (measured on a 64-run batch of case A).
_WRITE_OPTIONS: dict[str, Any] = {
    "compression": "zstd",
    "compression_level": 1,
    "write_statistics": True,
    "version": "2.6",
    "data_page_version": "1.0",
    "store_schema": True,
}

TableLike = pa.Table | pa.RecordBatch | pd.DataFrame | Mapping[str, Any]


def _as_table(table: TableLike) -> pa.Table:
    if isinstance(table, pa.Table):
        return table
    if isinstance(table, pa.RecordBatch):
        return pa.Table.from_batches([table])
    if isinstance(table, pd.DataFrame):
        return pa.Table.from_pandas(table, preserve_index=False)
    if isinstance(table, Mapping):
        return pa.table(dict(table))
    raise TypeError(f"expected a pyarrow Table, DataFrame or mapping of columns, got {type(table)}")


def _kind(t: pa.DataType) -> str:
    if pa.types.is_dictionary(t):
        return _kind(t.value_type)
    if pa.types.is_string(t) or pa.types.is_large_string(t) or pa.types.is_string_view(t):
        return "string"
    if pa.types.is_integer(t):
        return "integer"
    if pa.types.is_floating(t):
        return "float"
    if pa.types.is_list(t) or pa.types.is_large_list(t) or pa.types.is_list_view(t):
        return f"list<{_kind(t.value_type)}>"
    return str(t)


def compatible_type(got: pa.DataType, expected: pa.DataType) -> bool:
    """Whether a column of type ``got`` may be cast to the schema's ``expected`` type: the same kind of
    value in another width or encoding. Other writers (pandas, hand-written files) store strings as
    ``large_string`` or dictionaries, integers as int64 and floats as float64; those are cast, safely (an
    integer that does not fit, or a float with a fraction where an integer is expected, is an error), while a
    string where a number is expected, or a number where a string is, is rejected by its type (pyarrow would
    parse ``"3"`` into a number). The null type (an empty column built from an empty list) fits any type."""
    numeric = {"integer", "float"}
    kg, ke = _kind(got), _kind(expected)
    if kg == ke or kg == "null" or (kg in numeric and ke in numeric):
        return True
    return ke.startswith("list<") and kg.startswith("list<") and {kg[5:-1], ke[5:-1]} <= numeric


def conform(table_name: str, table: TableLike, *, where: str | None = None) -> pa.Table:
    """Cast ``table`` to the schema of ``table_name`` (column order, types, no nulls) or raise SwarmkitError.

    Casts are *safe*: an integer that does not fit its compact type, or a float with a fraction where an
    integer is expected, is an error rather than silently wrapped. ``where`` starts the messages (a file's
    path; default: "<table> table").
    """
    schema = schemas.TABLES[table_name]
    tbl = _as_table(table)
    where = where or f"{table_name} table"
    names = set(tbl.column_names)
    missing = [f.name for f in schema if f.name not in names]
    extra = sorted(names - set(schema.names))
    if missing or extra:
        parts = []
        if missing:
            parts.append(f"missing column(s) {', '.join(missing)}")
        if extra:
            parts.append(f"unexpected column(s) {', '.join(extra)}")
        raise SwarmkitError(f"{where}: {'; '.join(parts)}; expected columns {', '.join(schema.names)}")
    columns = []
    for f in schema:
        col = tbl.column(f.name)
        if col.null_count:
            raise SwarmkitError(f"{where}: column {f.name} has {col.null_count} missing value(s)")
        if not compatible_type(col.type, f.type):
            raise SwarmkitError(f"{where}: column {f.name} has type {col.type}; expected {f.type}")
        try:
            columns.append(col.cast(f.type, safe=True))
        except (pa.ArrowInvalid, pa.ArrowNotImplementedError) as exc:
            raise SwarmkitError(
                f"{where}: column {f.name} of type {col.type} cannot be stored as {f.type} ({exc})"
            ) from None
    return pa.Table.from_arrays(columns, schema=schema)


def _dictionary_columns(schema: pa.Schema) -> list[str] | bool:
    names = [f.name for f in schema if pa.types.is_string(f.type)]
    return names or False


class TableWriter:
    """Streams rows of one table into a Parquet file in row groups of exactly :data:`ROW_GROUP_ROWS` rows.

    Rows may arrive in batches of any size (a batch of runs, a shard's row group...): they are buffered and
    cut into fixed row groups, so the file is the same whatever the batching. The caller owns atomicity
    (write to a path from :func:`atomic_path`).
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        table_name: str,
        *,
        config: Mapping[str, Any] | None = None,
        shard: tuple[int, int] | None = None,
        row_group_rows: int | None = None,
    ) -> None:
        self.table_name = table_name
        self.schema = schemas.schema_for(table_name, config, shard)
        self.row_group_rows = int(row_group_rows or ROW_GROUP_ROWS)
        self.rows_written = 0
        self._buffer: list[pa.Table] = []
        self._buffered = 0
        self._writer = pq.ParquetWriter(
            str(path), self.schema, use_dictionary=_dictionary_columns(self.schema), **_WRITE_OPTIONS
        )

    def write(self, table: TableLike) -> None:
        """Append rows (cast to the table's schema; a SwarmkitError if they do not fit it)."""
        tbl = conform(self.table_name, table)
        if tbl.num_rows == 0:
            return
        self._buffer.append(tbl)
        self._buffered += tbl.num_rows
        if self._buffered >= self.row_group_rows:
            self._flush(final=False)

    def _flush(self, *, final: bool) -> None:
        if not self._buffered:
            return
        data = pa.concat_tables(self._buffer).combine_chunks()
        n = self.row_group_rows
        start = 0
        while data.num_rows - start >= n or (final and start < data.num_rows):
            chunk = data.slice(start, min(n, data.num_rows - start))
            # A fresh contiguous copy, so a row group's bytes do not depend on where it sat in the buffer.
            chunk = chunk.combine_chunks().replace_schema_metadata(self.schema.metadata)
            self._writer.write_table(chunk, row_group_size=n)
            start += chunk.num_rows
        rest = data.slice(start)
        self._buffer = [rest] if rest.num_rows else []
        self._buffered = rest.num_rows
        self.rows_written += start

    def close(self) -> None:
        """Write the last (partial) row group and the footer."""
        self._flush(final=True)
        self._writer.close()

    def __enter__(self) -> TableWriter:
        return self

    def __exit__(self, exc_type: object, exc: object, tb: object) -> None:
        if exc_type is None:
            self.close()
        else:
            self._writer.close()


def write_table(
    path: str | os.PathLike[str],
    table_name: str,
    table: TableLike,
    *,
    config: Mapping[str, Any] | None = None,
    shard: tuple[int, int] | None = None,
) -> None:
    """Write one table atomically, cast and validated to its schema, with deterministic bytes.

    ``config`` (the producing options, JSON-serialisable) goes into the schema metadata as
    ``swarmkit.config``; ``shard=(i, k)`` marks the file as shard i of k (see :mod:`swarmkit.data.dataset`).
    """
    if table_name not in schemas.TABLES:
        raise SwarmkitError(f"unknown table {table_name!r}; expected one of {', '.join(schemas.TABLES)}")
    with atomic_path(path) as tmp, TableWriter(tmp, table_name, config=config, shard=shard) as writer:
        writer.write(table)


@dataclass(frozen=True)
class TableInfo:
    """What the footer of a validated table file says: its schema metadata and size."""

    path: Path
    table: str
    config: dict[str, Any]
    shard: tuple[int, int] | None
    num_rows: int


def _open(path: str | os.PathLike[str], table_name: str) -> tuple[pq.ParquetFile, TableInfo]:
    """Open a table file and validate its schema against ``table_name``; SwarmkitError naming the file."""
    if table_name not in schemas.TABLES:
        raise SwarmkitError(f"unknown table {table_name!r}; expected one of {', '.join(schemas.TABLES)}")
    p = Path(path)
    if not p.is_file():
        raise SwarmkitError(f"{p}: no such file; expected the {table_name} table of a dataset")
    try:
        pf = pq.ParquetFile(p)
        file_schema = pf.schema_arrow
    except (pa.ArrowInvalid, OSError) as exc:
        raise SwarmkitError(f"{p}: not a Parquet file ({exc})") from None
    meta = file_schema.metadata or {}
    found_table = meta.get(schemas.KEY_TABLE)
    # A file without swarmkit metadata (written by pandas, pyarrow or by hand from docs/formats.md) is read as
    # the table the caller asks for: its columns are checked and cast like any other; it has no config.
    if found_table is not None and found_table.decode() != table_name:
        raise SwarmkitError(f"{p}: holds the {found_table.decode()} table; expected the {table_name} table")
    version = meta.get(schemas.KEY_VERSION, str(schemas.SCHEMA_VERSION).encode()).decode()
    if version != str(schemas.SCHEMA_VERSION):
        raise SwarmkitError(
            f"{p}: schema version {version}; this swarmkit reads version {schemas.SCHEMA_VERSION} "
            "(regenerate the dataset)"
        )
    expected = schemas.TABLES[table_name]
    plain = (
        ""
        if found_table is not None
        else f" (a file without swarmkit metadata, read as the {table_name} table)"
    )
    missing = [f.name for f in expected if f.name not in file_schema.names]
    if missing:
        raise SwarmkitError(f"{p}: missing column(s) {', '.join(missing)} of the {table_name} table{plain}")
    for f in expected:
        got = file_schema.field(f.name).type
        if not compatible_type(got, f.type):
            raise SwarmkitError(f"{p}: column {f.name} has type {got}; expected {f.type}")
    extra = [n for n in file_schema.names if n not in expected.names and not _PANDAS_INDEX.fullmatch(n)]
    if extra:
        raise SwarmkitError(f"{p}: unexpected column(s) {', '.join(extra)} in the {table_name} table")
    try:
        config = json.loads(meta.get(schemas.KEY_CONFIG, b"{}"))
        shard_meta = meta.get(schemas.KEY_SHARD)
        shard = None
        if shard_meta is not None:
            s = json.loads(shard_meta)
            shard = (int(s["index"]), int(s["count"]))
    except (ValueError, KeyError, TypeError) as exc:
        raise SwarmkitError(f"{p}: malformed swarmkit metadata ({exc})") from None
    return pf, TableInfo(p, table_name, config, shard, pf.metadata.num_rows)


def table_info(path: str | os.PathLike[str], table_name: str) -> TableInfo:
    """Validate a table file's schema and return its metadata, without reading the data."""
    return _open(path, table_name)[1]


def _read(path: str | os.PathLike[str], table_name: str) -> tuple[pa.Table, TableInfo]:
    pf, info = _open(path, table_name)
    try:
        tbl = pf.read(columns=schemas.TABLES[table_name].names)
    except (pa.ArrowInvalid, OSError) as exc:
        raise SwarmkitError(f"{info.path}: unreadable Parquet data ({exc})") from None
    tbl = conform(table_name, tbl, where=str(info.path))
    return tbl.replace_schema_metadata(pf.schema_arrow.metadata), info


def read_table(path: str | os.PathLike[str], table_name: str) -> pa.Table:
    """Read one table, validating its schema; a SwarmkitError names the file and the problem.

    The result has exactly the schema of :data:`swarmkit.data.schemas.TABLES` ``[table_name]`` (with the
    file's schema metadata).
    """
    return _read(path, table_name)[0]


def iter_table(path: str | os.PathLike[str], table_name: str) -> Iterator[pa.Table]:
    """The rows of a validated table file, one row group at a time (bounded memory)."""
    pf, info = _open(path, table_name)
    for i in range(pf.num_row_groups):
        try:
            yield conform(
                table_name,
                pf.read_row_group(i, columns=schemas.TABLES[table_name].names),
                where=str(info.path),
            )
        except (pa.ArrowInvalid, OSError) as exc:
            raise SwarmkitError(f"{info.path}: unreadable Parquet data ({exc})") from None


@dataclass
class Dataset:
    """The three tables of a dataset folder as pandas DataFrames, plus what produced them.

    Attributes:
        path: the folder.
        case: the case-study name (one per dataset).
        config: the producing options (``swarmkit.config``; without shard information).
        runs, log, transitions: the tables (columns as in docs/formats.md; compact dtypes kept).
        shard: ``(i, k)`` when the folder holds shard i of k rather than a whole dataset.
    """

    path: Path
    case: str
    config: dict[str, Any]
    runs: pd.DataFrame
    log: pd.DataFrame
    transitions: pd.DataFrame
    shard: tuple[int, int] | None = field(default=None)

    @property
    def run_ids(self) -> np.ndarray:
        """Run ids in table order (ascending)."""
        return self.runs["run_id"].to_numpy()

    def policies(self, n_actions: int) -> np.ndarray:
        """The runs' policies as float64 ``(n_runs, n_states, n_actions)``, in run order."""
        flat = [np.asarray(p, dtype=np.float64) for p in self.runs["policy"]]
        if not flat:
            return np.zeros((0, 0, n_actions))
        return np.stack(flat).reshape(len(flat), -1, n_actions)


TABLE_FILES = {name: f"{name}.parquet" for name in schemas.TABLES}


def read_dataset(folder: str | os.PathLike[str]) -> Dataset:
    """Read and cross-check a dataset folder (runs, log, transitions).

    Checks, beyond each table's schema: the three files come from the same producing config; run ids are
    unique; the dataset holds one case; every run id of the log and of the transitions is a run of the runs
    table; and (when the log has rows) every run has log rows.
    """
    root = Path(folder)
    if not root.is_dir():
        raise SwarmkitError(
            f"{root}: no such dataset folder; expected a folder with {', '.join(TABLE_FILES.values())}"
        )
    absent = [f for f in TABLE_FILES.values() if not (root / f).is_file()]
    if absent:
        raise SwarmkitError(f"{root}: missing table file(s) {', '.join(absent)} of a dataset")
    tables: dict[str, pa.Table] = {}
    infos: dict[str, TableInfo] = {}
    for name, fname in TABLE_FILES.items():
        tables[name], infos[name] = _read(root / fname, name)
    runs_info = infos["runs"]
    for name in ("log", "transitions"):
        if infos[name].config != runs_info.config or infos[name].shard != runs_info.shard:
            raise SwarmkitError(
                f"{root / TABLE_FILES[name]}: written by a different job than {runs_info.path.name} "
                "(its swarmkit.config or shard differs)"
            )
    runs = tables["runs"].to_pandas()
    run_ids = runs["run_id"].to_numpy()
    if len(np.unique(run_ids)) != len(run_ids):
        raise SwarmkitError(f"{runs_info.path}: run ids are not unique")
    cases = sorted(set(runs["case"]))
    if len(cases) > 1:
        raise SwarmkitError(
            f"{runs_info.path}: holds runs of several cases ({', '.join(cases)}); expected one"
        )
    case = cases[0] if cases else str(runs_info.config.get("case", ""))
    if "case" in runs_info.config and runs_info.config["case"] != case:
        raise SwarmkitError(
            f"{runs_info.path}: runs of case {case} but the config says case {runs_info.config['case']}"
        )
    known = set(run_ids.tolist())
    for name in ("log", "transitions"):
        ids = np.unique(tables[name].column("run_id").to_numpy())
        stray = [int(i) for i in ids if int(i) not in known]
        if stray:
            raise SwarmkitError(
                f"{root / TABLE_FILES[name]}: run id(s) {', '.join(map(str, stray[:5]))} "
                "are not in runs.parquet"
            )
        if name == "log" and len(ids) and len(ids) != len(known):
            lacking = sorted(known - set(ids.tolist()))
            raise SwarmkitError(
                f"{root / TABLE_FILES[name]}: no rows for run id(s) {', '.join(map(str, lacking[:5]))} "
                "of runs.parquet"
            )
    return Dataset(
        path=root,
        case=case,
        config=runs_info.config,
        runs=runs,
        log=tables["log"].to_pandas(),
        transitions=tables["transitions"].to_pandas(),
        shard=runs_info.shard,
    )


def hash_table(df: pd.DataFrame) -> str:
    """SHA-256 of a table's column names, dtypes and values, independent of pandas' row index.

    List-valued columns (the runs table's ``policy``) are hashed element by element, so two datasets with the
    same runs hash equal and any changed run (seed, swarm size, policy, fitness...) changes the hash.
    """
    h = hashlib.sha256(b"swarmkit.table.v1")
    for name in df.columns:
        col = df[name]
        h.update(str(name).encode())
        h.update(str(col.dtype).encode())
        if pd.api.types.is_numeric_dtype(col.dtype) or pd.api.types.is_bool_dtype(col.dtype):
            h.update(np.ascontiguousarray(col.to_numpy()).tobytes())
        else:
            for v in col.tolist():
                if isinstance(v, np.ndarray | list | tuple):
                    h.update(np.ascontiguousarray(np.asarray(v, dtype=np.float64)).tobytes())
                else:
                    h.update(repr(v).encode())
                h.update(b"\x00")
    return h.hexdigest()


def write_csv(df: pd.DataFrame, path: str | os.PathLike) -> Path:
    """Write a DataFrame as CSV atomically."""
    path = Path(path)
    with atomic_path(path) as tmp:
        df.to_csv(tmp, index=False)
    return path
