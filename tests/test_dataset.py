"""Datasets: seeding contract, sharding, byte-identical combining, determinism, tables from a BatchResult."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from swarmkit import seeding
from swarmkit.cases import get_case
from swarmkit.data import dataset as dsmod
from swarmkit.data import io, read_dataset
from swarmkit.data.dataset import parse_robots, parse_shard, result_tables, shard_range
from swarmkit.data.samples import count_arrays, state_fractions
from swarmkit.errors import SwarmkitError
from swarmkit.policy import Policy, write_policy
from swarmkit.steps.simulate import combine_datasets, simulate_dataset

FILES = ("runs.parquet", "log.parquet", "transitions.parquet")
SMALL = {"n_runs": 10, "robots": (1, 6), "duration": 3.0, "root_seed": 11, "progress": False}


def _bytes(folder) -> dict[str, bytes]:
    return {f: (folder / f).read_bytes() for f in FILES}


def test_parsers_and_shard_ranges():
    assert parse_robots("1-30") == (1, 30)
    assert parse_robots("30") == (30, 30)
    assert parse_robots(" 2 - 4 ") == (2, 4)
    for bad in ("a-b", "1-", "1-2-3", ""):
        with pytest.raises(SwarmkitError, match="--robots"):
            parse_robots(bad)
    assert parse_shard("0/4") == (0, 4)
    with pytest.raises(SwarmkitError, match="--shard"):
        parse_shard("1of4")
    for n, k in ((10, 4), (3, 5), (500, 4), (7, 1)):
        blocks = [shard_range(n, i, k) for i in range(k)]
        assert [i for b in blocks for i in b] == list(range(n))  # contiguous, every run once


def test_result_tables_on_synthetic_batch():
    """Rows only for real robots, (run, time, robot) order, non-zero counts, env as action -1."""
    n_runs, n_samples, pad = 2, 3, 4
    state = np.full((n_runs, n_samples, pad), -1, dtype=np.int8)
    state[0, :, :2] = [[0, 1], [1, 1], [2, -1]]
    state[1, :, :4] = 3
    x = np.full((n_runs, n_samples, pad), np.nan, dtype=np.float32)
    x[0, :, :2] = 1.5
    x[1] = 2.5
    counts = np.zeros((n_runs, 2, 4, 4), dtype=np.int64)
    counts[0, 0, 1, 2] = 5
    counts[1, 1, 3, 0] = 2  # environment
    result = SimpleNamespace(
        duration=1.5,
        n_robots=np.array([2, 4]),
        fitness=np.array([1.0, 2.0]),
        log_time=np.array([0.5, 1.0, 1.5]),
        log_fitness=np.array([[1.0, 1.5, 2.0], [3.0, 3.5, 4.0]]),
        log_x=x,
        log_y=x,
        log_heading=x,
        log_state=state,
        counts=counts,
    )
    planned = [
        dsmod.PlannedRun(7, SimpleNamespace(policy=np.full((4, 1), 0.25)), "square20"),
        dsmod.PlannedRun(8, SimpleNamespace(policy=np.full((4, 1), 0.5)), "random"),
    ]
    t = result_tables(result, planned, case="A", dataset="vs1", root_seed=3, policy_source="random")
    log = t["log"].to_pandas()
    assert len(log) == n_samples * (2 + 4)
    assert not log["x"].isna().any()  # padding left out
    assert log["run_id"].tolist() == [7] * 6 + [8] * 12
    assert log["robot"].tolist()[:6] == [0, 1, 0, 1, 0, 1]
    assert log["time"].tolist()[:6] == [0.5, 0.5, 1.0, 1.0, 1.5, 1.5]
    assert log["state"].tolist()[:6] == [0, 1, 1, 1, 2, -1]
    assert log["fitness"].tolist()[6:10] == [3.0, 3.0, 3.0, 3.0]
    tr = t["transitions"].to_pandas()
    assert tr.values.tolist() == [[7, 1, 2, 0, 5], [8, 3, 0, -1, 2]]
    runs = t["runs"].to_pandas()
    assert runs["run_id"].tolist() == [7, 8] and runs["arena"].tolist() == ["square20", "random"]
    assert runs["policy"].iloc[1].tolist() == [0.5] * 4
    # The framework's helpers read these tables back to the engine's arrays.
    np.testing.assert_array_equal(count_arrays(tr, 4, 1, run_ids=[7, 8]), counts)
    fr = state_fractions(log, 4)
    np.testing.assert_allclose(fr[0].P_s, [[0.5, 0.5, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]])
    np.testing.assert_array_equal(fr[1].F_g, [3.0, 3.5, 4.0])


def test_runs_follow_the_seeding_contract(tmp_path):
    case = get_case("A")
    out = simulate_dataset("A", dataset="vs1", out=tmp_path / "d", **SMALL)
    ds = read_dataset(out)
    assert ds.case == "A" and ds.shard is None
    assert ds.run_ids.tolist() == list(range(10))
    assert ds.config["n_runs"] == 10 and ds.config["robots"] == [1, 6] and ds.config["dataset"] == "vs1"
    for i, row in ds.runs.iterrows():
        streams = seeding.run_streams(seeding.run_seed(11, "A", "vs1", i))
        n = int(seeding.rng(streams["swarm_size"]).integers(1, 7))
        assert row["n_robots"] == n
        np.testing.assert_array_equal(
            row["policy"], case.random_policy(seeding.rng(streams["policy"])).ravel()
        )
        assert row["duration"] == 3.0 and row["root_seed"] == 11 and row["policy_source"] == "random"
    # log rows: one per robot per sample (every 10 steps from 0.5 s)
    per_run = ds.log.groupby("run_id").size().to_numpy()
    np.testing.assert_array_equal(per_run, ds.runs["n_robots"].to_numpy() * 6)
    last = ds.log.groupby("run_id")["fitness"].last().to_numpy()
    np.testing.assert_array_equal(last, ds.runs["fitness"].to_numpy())
    assert (ds.transitions["count"] > 0).all()


def test_same_seed_same_bytes_other_seed_other_bytes(tmp_path, monkeypatch):
    monkeypatch.setattr(io, "ROW_GROUP_ROWS", 50)
    a = simulate_dataset("B1", dataset="train", out=tmp_path / "a", **SMALL)
    monkeypatch.setattr(dsmod, "BATCH_RUNS", 3)  # batching must not change the bytes
    b = simulate_dataset("B1", dataset="train", out=tmp_path / "b", **SMALL)
    assert _bytes(a) == _bytes(b)
    c = simulate_dataset("B1", dataset="train", out=tmp_path / "c", **{**SMALL, "root_seed": 12})
    assert _bytes(c)["log.parquet"] != _bytes(a)["log.parquet"]


def test_four_shards_combine_to_the_single_job_bytes(tmp_path, monkeypatch):
    # Small row groups so that row-group boundaries fall inside shards, not on their edges.
    monkeypatch.setattr(io, "ROW_GROUP_ROWS", 37)
    monkeypatch.setattr(dsmod, "BATCH_RUNS", 2)
    opts = {**SMALL, "n_runs": 11}
    single = simulate_dataset("A", dataset="train", out=tmp_path / "single", **opts)
    shards = [
        simulate_dataset("A", dataset="train", shard=(i, 4), out=tmp_path / f"s{i}", **opts) for i in range(4)
    ]
    part = read_dataset(shards[1])
    assert part.shard == (1, 4) and part.run_ids.tolist() == list(shard_range(11, 1, 4))
    combined = combine_datasets(tmp_path / "combined", list(reversed(shards)))  # any order
    assert _bytes(combined) == _bytes(single)
    assert read_dataset(combined).shard is None


def test_combine_rejects_bad_shard_sets(tmp_path):
    opts = {**SMALL, "n_runs": 4}
    s = [
        simulate_dataset("A", dataset="train", shard=(i, 2), out=tmp_path / f"s{i}", **opts) for i in range(2)
    ]
    other = simulate_dataset("A", dataset="vs1", shard=(1, 2), out=tmp_path / "o1", **opts)
    whole = simulate_dataset("A", dataset="train", out=tmp_path / "whole", **opts)
    three = simulate_dataset("A", dataset="train", shard=(2, 3), out=tmp_path / "t2", **opts)
    cases = [
        ([s[0]], r"shard\(s\) 1/2 missing"),
        ([s[0], s[0]], "given twice"),
        ([s[0], other], "different dataset"),
        ([s[0], whole], "holds a whole dataset, not a shard"),
        ([s[0], three], "shard of 3 shards"),
        ([s[0], tmp_path / "absent"], "no such shard folder"),
    ]
    for folders, message in cases:
        with pytest.raises(SwarmkitError, match=message):
            combine_datasets(tmp_path / "out", folders)
        assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())
    # A shard whose runs table lost a run (same metadata): caught before anything is written.
    info = io.table_info(s[1] / "runs.parquet", "runs")
    runs = io.read_table(s[1] / "runs.parquet", "runs")
    io.write_table(s[1] / "runs.parquet", "runs", runs.slice(1), config=info.config, shard=info.shard)
    with pytest.raises(SwarmkitError, match=r"does not hold exactly run ids 2..3, shard 1/2 of 4 runs"):
        combine_datasets(tmp_path / "out", s)
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


def test_fixed_policy_file_and_random_arenas(tmp_path):
    case = get_case("C")
    matrix = np.linspace(0.1, 0.9, case.n_states)[:, None]
    pfile = tmp_path / "c.yaml"
    write_policy(pfile, Policy("C", matrix))
    out = simulate_dataset(
        "C", dataset="vs3", arena="random", policy=pfile, out=tmp_path / "d", **{**SMALL, "n_runs": 3}
    )
    ds = read_dataset(out)
    assert ds.runs["policy_source"].tolist() == [str(pfile)] * 3
    for p in ds.runs["policy"]:
        np.testing.assert_array_equal(p, matrix.ravel())
    assert ds.runs["arena"].tolist() == ["random"] * 3
    # a forager has no state before it first reaches the nest: -1, never out of range
    assert ds.log["state"].min() >= -1 and ds.log["state"].max() < case.n_states


def test_errors_leave_no_file(tmp_path):
    out = tmp_path / "d"
    bad = [
        ({"robots": (0, 5)}, "swarm size 0: expected at least 1 robot"),
        ({"robots": (5, 2)}, "expected LO <= HI"),
        ({"duration": 0.0}, "duration 0.0: expected a positive number"),
        ({"duration": float("nan")}, "duration nan"),
        ({"n_runs": 0}, "number of runs 0"),
        ({"root_seed": -1}, "seed -1"),
        ({"shard": (4, 4)}, "shard 4/4"),
        ({"dataset": "a/b"}, "dataset name 'a/b'"),
        ({"arena": str(tmp_path / "none.txt")}, "none.txt"),
        ({"policy": str(tmp_path / "none.yaml")}, "no such policy file"),
        ({"threads": 0}, "threads 0"),
    ]
    for kwargs, message in bad:
        opts = {**SMALL, "dataset": "train", "out": out, **kwargs}
        with pytest.raises(SwarmkitError, match=message):
            simulate_dataset("A", **opts)
        assert not out.exists() or not any(out.iterdir()), kwargs


def test_random_arenas_shard_like_a_single_job(tmp_path):
    """A new seeded arena per run: each run's arena comes from its own stream, so shards agree too."""
    opts = {**SMALL, "n_runs": 5, "arena": "random"}
    single = simulate_dataset("C", dataset="vs3", out=tmp_path / "single", **opts)
    shards = [
        simulate_dataset("C", dataset="vs3", shard=(i, 2), out=tmp_path / f"s{i}", **opts) for i in range(2)
    ]
    assert _bytes(combine_datasets(tmp_path / "combined", shards)) == _bytes(single)
    xs = read_dataset(single).log.groupby("run_id")["x"].agg(["min", "max"])
    assert len({tuple(r) for r in xs.round(3).to_numpy()}) == 5  # runs differ (arenas and spawns)
