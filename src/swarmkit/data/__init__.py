"""Datasets on disk: explicit Parquet schemas, atomic deterministic writers, validating readers.

A dataset is a folder with ``runs.parquet``, ``log.parquet`` and ``transitions.parquet`` (docs/formats.md).
"""

from swarmkit.data.io import (
    ROW_GROUP_ROWS,
    TABLE_FILES,
    Dataset,
    TableInfo,
    TableWriter,
    iter_table,
    read_dataset,
    read_table,
    table_info,
    write_table,
)
from swarmkit.data.schemas import SCHEMA_VERSION, TABLES

__all__ = [
    "ROW_GROUP_ROWS",
    "SCHEMA_VERSION",
    "TABLES",
    "TABLE_FILES",
    "Dataset",
    "TableInfo",
    "TableWriter",
    "iter_table",
    "read_dataset",
    "read_table",
    "table_info",
    "write_table",
]
