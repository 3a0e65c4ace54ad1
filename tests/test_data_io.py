"""Schemas, atomic deterministic writers and validating readers of swarmkit.data."""

from __future__ import annotations

import json

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from conftest import write_tables

from swarmkit.data import io, schemas
from swarmkit.data.io import (
    TableWriter,
    atomic_path,
    read_dataset,
    read_table,
    table_info,
    write_table,
)
from swarmkit.errors import SwarmkitError


def _runs(n: int = 3, case: str = "A") -> dict:
    return {
        "run_id": np.arange(n),
        "case": [case] * n,
        "dataset": ["train"] * n,
        "root_seed": [5] * n,
        "n_robots": np.arange(1, n + 1),
        "arena": ["square20"] * n,
        "duration": [20.0] * n,
        "policy_source": ["random"] * n,
        "policy": [list(np.linspace(0, 1, 8) / (i + 1)) for i in range(n)],
        "fitness": np.linspace(1, 2, n),
    }


def _log(n_runs: int = 3, n_samples: int = 4, seed: int = 0) -> dict:
    rng = np.random.default_rng(seed)
    rows = [(r, 0.5 * (s + 1), k) for r in range(n_runs) for s in range(n_samples) for k in range(r + 1)]
    run, time, robot = (np.array(c) for c in zip(*rows, strict=True))
    n = len(run)
    return {
        "run_id": run,
        "time": time,
        "robot": robot,
        "x": rng.normal(size=n),
        "y": rng.normal(size=n),
        "heading": rng.uniform(-3, 3, n),
        "state": rng.integers(-1, 8, n),
        "fitness": (run * 10 + time).astype(float),
    }


def _transitions(n_runs: int = 3) -> dict:
    return {
        "run_id": [r for r in range(n_runs) for _ in range(2)],
        "from_state": [0, 1] * n_runs,
        "to_state": [1, 2] * n_runs,
        "action": [0, -1] * n_runs,
        "count": [3, 4] * n_runs,
    }


def _write_dataset(folder, n_runs: int = 3, config: dict | None = None) -> None:
    config = config if config is not None else {"case": "A", "n_runs": n_runs}
    tables = {"runs": _runs(n_runs), "log": _log(n_runs), "transitions": _transitions(n_runs)}
    write_tables(folder, **tables, config=config)


def test_schemas_have_units_compact_types_and_metadata():
    assert schemas.LOG.field("state").type == pa.int8()
    assert schemas.LOG.field("robot").type == pa.int16()
    assert schemas.TRANSITIONS.field("action").type == pa.int8()
    assert schemas.unit("log", "x") == "m"
    assert schemas.unit("log", "heading") == "rad"
    assert schemas.unit("runs", "duration") == "s"
    assert schemas.unit("log", "state") is None
    s = schemas.schema_for("log", {"b": 1, "a": [1, 2]}, shard=(1, 4))
    assert s.metadata[schemas.KEY_TABLE] == b"log"
    assert s.metadata[schemas.KEY_VERSION] == str(schemas.SCHEMA_VERSION).encode()
    assert s.metadata[schemas.KEY_CONFIG] == b'{"a":[1,2],"b":1}'  # canonical: sorted, compact
    assert json.loads(s.metadata[schemas.KEY_SHARD]) == {"index": 1, "count": 4}


@pytest.mark.parametrize("name,maker", [("runs", _runs), ("log", _log), ("transitions", _transitions)])
def test_round_trip_keeps_values_types_and_metadata(tmp_path, name, maker):
    data = maker()
    path = tmp_path / f"{name}.parquet"
    write_table(path, name, data, config={"case": "A", "x": 1.5})
    tbl = read_table(path, name)
    assert tbl.schema.equals(schemas.TABLES[name], check_metadata=False)
    for col, values in data.items():
        got = tbl.column(col).to_pylist()
        if name == "log" and col in ("x", "y", "heading"):
            np.testing.assert_array_equal(got, np.asarray(values, np.float32))
        elif col == "policy":
            assert got == values
        else:
            assert got == np.asarray(values).tolist()
    info = table_info(path, name)
    assert info.config == {"case": "A", "x": 1.5}
    assert info.shard is None
    assert info.num_rows == len(data["run_id"])
    # Field metadata (units) survives the file.
    assert tbl.schema.field("run_id").metadata[b"description"]
    if name == "log":
        assert tbl.schema.field("x").metadata[b"unit"] == b"m"


def test_bytes_are_deterministic_and_independent_of_batching(tmp_path, monkeypatch):
    monkeypatch.setattr(io, "ROW_GROUP_ROWS", 7)
    data = _log(n_runs=5, n_samples=3)
    write_table(tmp_path / "a.parquet", "log", data, config={"k": 1})
    write_table(tmp_path / "b.parquet", "log", data, config={"k": 1})
    tbl = io.conform("log", data)
    with atomic_path(tmp_path / "c.parquet") as tmp, TableWriter(tmp, "log", config={"k": 1}) as w:
        for start, stop in ((0, 3), (3, 4), (4, 20), (20, tbl.num_rows)):
            w.write(tbl.slice(start, stop - start))
    a, b, c = ((tmp_path / f"{x}.parquet").read_bytes() for x in "abc")
    assert a == b == c
    assert pq.ParquetFile(tmp_path / "a.parquet").num_row_groups == -(-tbl.num_rows // 7)
    write_table(tmp_path / "d.parquet", "log", data, config={"k": 2})
    assert (tmp_path / "d.parquet").read_bytes() != a


def test_writer_rejects_bad_tables_with_clear_messages(tmp_path):
    data = _log()
    del data["x"]
    with pytest.raises(SwarmkitError, match="missing column.*x"):
        write_table(tmp_path / "log.parquet", "log", data)
    data = _log()
    data["robot"] = data["robot"] + 40000  # does not fit int16
    with pytest.raises(SwarmkitError, match="column robot.*int16"):
        write_table(tmp_path / "log.parquet", "log", data)
    data = _log()
    data["extra"] = data["x"]
    with pytest.raises(SwarmkitError, match="unexpected column.*extra"):
        write_table(tmp_path / "log.parquet", "log", data)
    assert list(tmp_path.iterdir()) == []  # nothing left behind, not even a temporary file


def test_atomic_path_removes_temporary_on_error_and_keeps_old_file(tmp_path):
    target = tmp_path / "f.txt"
    target.write_text("old")
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        tmp.write_text("half")
        raise RuntimeError("boom")
    assert target.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.txt"]
    with atomic_path(target) as tmp:
        assert tmp.parent == target.parent
        tmp.write_text("new")
    assert target.read_text() == "new"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.txt"]


def test_reader_errors_name_the_file_and_the_problem(tmp_path):
    missing = tmp_path / "nope.parquet"
    with pytest.raises(SwarmkitError, match=f"{missing}: no such file"):
        read_table(missing, "log")
    junk = tmp_path / "junk.parquet"
    junk.write_text("this is not parquet")
    with pytest.raises(SwarmkitError, match=f"{junk}: not a Parquet file"):
        read_table(junk, "log")
    runs = tmp_path / "runs.parquet"
    write_table(runs, "runs", _runs())
    with pytest.raises(SwarmkitError, match=f"{runs}: holds the runs table; expected the log table"):
        read_table(runs, "log")
    # A Parquet file written by someone else: no swarmkit metadata; read as the table asked for, and checked.
    foreign = tmp_path / "foreign.parquet"
    pq.write_table(pa.table({"run_id": [1]}), foreign)
    with pytest.raises(
        SwarmkitError,
        match=rf"{foreign}: missing column\(s\) time, robot, x, y, heading, state, fitness of the log table "
        r"\(a file without swarmkit metadata, read as the log table\)",
    ):
        read_table(foreign, "log")


def _rewrite(path, table: pa.Table, meta_from: pa.Schema) -> None:
    pq.write_table(table.replace_schema_metadata(meta_from.metadata), path)


def test_reader_rejects_missing_column_wrong_type_and_version(tmp_path):
    path = tmp_path / "log.parquet"
    write_table(path, "log", _log())
    good = pq.read_table(path)
    _rewrite(path, good.drop_columns(["heading"]), good.schema)
    with pytest.raises(SwarmkitError, match=f"{path}: missing column.*heading"):
        read_table(path, "log")
    state = good.schema.get_field_index("state")
    wrong = good.set_column(state, "state", good.column("state").cast(pa.string()))
    _rewrite(path, wrong, good.schema)
    with pytest.raises(SwarmkitError, match=f"{path}: column state has type string; expected int8"):
        read_table(path, "log")
    # Another integer width is cast (safely: a value that does not fit int8 is an error naming the file).
    wider = good.set_column(state, "state", good.column("state").cast(pa.int64()))
    _rewrite(path, wider, good.schema)
    assert read_table(path, "log").equals(good)
    too_big = wider.set_column(state, "state", pa.array(np.full(good.num_rows, 300), pa.int64()))
    _rewrite(path, too_big, good.schema)
    with pytest.raises(SwarmkitError, match=f"{path}: column state of type int64 cannot be stored as int8"):
        read_table(path, "log")
    meta = dict(good.schema.metadata)
    meta[schemas.KEY_VERSION] = b"999"
    pq.write_table(good.replace_schema_metadata(meta), path)
    with pytest.raises(SwarmkitError, match="schema version 999"):
        read_table(path, "log")
    extra = good.append_column("bonus", pa.array(np.zeros(good.num_rows)))
    _rewrite(path, extra, good.schema)
    with pytest.raises(SwarmkitError, match="unexpected column.*bonus"):
        read_table(path, "log")


def test_read_dataset_returns_typed_frames(tmp_path):
    _write_dataset(tmp_path, 3)
    ds = read_dataset(tmp_path)
    assert ds.case == "A"
    assert ds.config == {"case": "A", "n_runs": 3}
    assert ds.shard is None
    assert ds.log["state"].dtype == np.int8
    assert ds.log["x"].dtype == np.float32
    assert ds.runs["n_robots"].dtype == np.int16
    np.testing.assert_array_equal(ds.run_ids, [0, 1, 2])
    pol = ds.policies(1)
    assert pol.shape == (3, 8, 1)
    np.testing.assert_array_equal(pol[2, :, 0], np.linspace(0, 1, 8) / 3)


def test_read_dataset_checks_the_tables_agree(tmp_path):
    (tmp_path / "empty").mkdir()
    with pytest.raises(SwarmkitError, match="missing table file.*runs.parquet"):
        read_dataset(tmp_path / "empty")
    with pytest.raises(SwarmkitError, match="no such dataset folder"):
        read_dataset(tmp_path / "absent")
    d = tmp_path / "a"
    _write_dataset(d, 3)
    write_table(d / "transitions.parquet", "transitions", _transitions(3), config={"case": "A", "n_runs": 4})
    with pytest.raises(SwarmkitError, match="transitions.parquet: written by a different job"):
        read_dataset(d)
    d = tmp_path / "b"
    _write_dataset(d, 3)
    write_table(d / "runs.parquet", "runs", _runs(2), config={"case": "A", "n_runs": 3})
    with pytest.raises(SwarmkitError, match=r"log.parquet: run id\(s\) 2 are not in runs.parquet"):
        read_dataset(d)
    d = tmp_path / "c"
    _write_dataset(d, 3)
    runs = _runs(3)
    runs["case"] = ["A", "B1", "A"]
    write_table(d / "runs.parquet", "runs", runs, config={"case": "A", "n_runs": 3})
    with pytest.raises(SwarmkitError, match="several cases"):
        read_dataset(d)
    d = tmp_path / "d"
    _write_dataset(d, 3)
    write_table(d / "runs.parquet", "runs", _runs(4), config={"case": "A", "n_runs": 3})
    with pytest.raises(SwarmkitError, match=r"no rows for run id\(s\) 3"):
        read_dataset(d)


def test_empty_table_round_trip(tmp_path):
    empty = {k: [] for k in schemas.TRANSITIONS.names}
    write_table(tmp_path / "t.parquet", "transitions", empty)
    assert read_table(tmp_path / "t.parquet", "transitions").num_rows == 0


def test_a_plain_pandas_dataset_is_read_and_cast(tmp_path):
    """Three files written by pandas (pandas 3 stores strings as large_string, numbers as int64/float64) and
    without swarmkit metadata: read as a dataset, cast to the schemas (docs/formats.md)."""
    pd = pytest.importorskip("pandas")
    for name, table in (("runs", _runs()), ("log", _log()), ("transitions", _transitions())):
        frame = pd.DataFrame(table)
        if name == "runs":
            frame["case"] = frame["case"].astype("string[pyarrow]")
        frame.to_parquet(tmp_path / f"{name}.parquet", index=False)
    assert pq.read_schema(tmp_path / "runs.parquet").field("case").type in (pa.large_string(), pa.string())
    ds = read_dataset(tmp_path)
    assert ds.case == "A"
    assert ds.config == {}
    assert ds.log["state"].dtype == np.int8
    assert ds.runs["n_robots"].dtype == np.int16
    # large_string explicitly (what pandas 3 writes by default): cast, not rejected.
    runs = pa.table(_runs())
    runs = runs.set_column(1, "case", runs.column("case").cast(pa.large_string()))
    pq.write_table(runs, tmp_path / "runs.parquet")
    assert read_dataset(tmp_path).runs["case"].tolist() == ["A", "A", "A"]
