"""`swarmkit simulate` and `swarmkit combine` through swarmkit.cli.main: results and every bad input."""

from __future__ import annotations

import re

import numpy as np
import pytest
import yaml

from swarmkit.cli import main
from swarmkit.data import read_dataset

FAST = ["--runs", "4", "--duration", "2", "--seed", "3", "--no-progress"]


def _files(folder) -> list[str]:
    return sorted(p.name for p in folder.rglob("*") if p.is_file()) if folder.exists() else []


def test_simulate_writes_a_dataset_with_the_given_options(tmp_path, capsys):
    out = tmp_path / "d"
    rc = main(
        ["simulate", "B2", "--dataset", "vs2", "--robots", "7", "--arena", "square10", "--out", str(out)]
        + FAST
    )
    assert rc == 0
    assert _files(out) == ["log.parquet", "runs.parquet", "transitions.parquet"]
    ds = read_dataset(out)
    assert ds.case == "B2"
    assert ds.runs["n_robots"].tolist() == [7] * 4  # "--robots 7" means exactly 7
    assert set(ds.runs["arena"]) == {"square10"} and set(ds.runs["dataset"]) == {"vs2"}
    assert ds.config["duration"] == 2.0 and ds.config["root_seed"] == 3
    assert capsys.readouterr().err == ""  # --no-progress: nothing on stderr


def test_the_lanes_engine_is_recorded_and_its_shards_do_not_combine_with_scalar_ones(tmp_path, monkeypatch):
    from swarmkit.sim import lanes

    if not lanes.numba_tested():
        pytest.skip("the lanes engine falls back to the scalar one on this numba")
    shard = ["simulate", "A", "--runs", "4", "--duration", "2", "--no-progress", "--shard"]
    assert main(shard + ["0/2", "--out", str(tmp_path / "s0")]) == 0
    assert "numba_engine" not in read_dataset(tmp_path / "s0").config  # scalar: the files as before
    monkeypatch.setenv("SWARMKIT_ENGINE", "lanes")
    assert main(shard + ["1/2", "--out", str(tmp_path / "s1")]) == 0
    assert read_dataset(tmp_path / "s1").config["numba_engine"] == "lanes"
    rc = main(["combine", str(tmp_path / "s0"), str(tmp_path / "s1"), "--out", str(tmp_path / "all")])
    assert rc == 2 and not (tmp_path / "all").exists()


def test_simulate_defaults_come_from_the_case(tmp_path):
    out = tmp_path / "d"
    assert main(["simulate", "C", "--runs", "2", "--no-progress", "--out", str(out)]) == 0
    ds = read_dataset(out)
    assert ds.config["robots"] == [1, 20] and ds.config["duration"] == 500.0
    assert (
        ds.config["arena"] == "square20" and ds.config["policy"] == "random" and ds.config["root_seed"] == 0
    )
    assert ds.config["dataset"] == "train"


def test_param_override_is_recorded(tmp_path):
    out = tmp_path / "d"
    assert main(["simulate", "B1", "--param", "decision_period=41", "--out", str(out)] + FAST) == 0
    assert read_dataset(out).config["params"]["decision_period"] == 41.0


def test_shards_and_combine_through_the_cli(tmp_path):
    single, shards = tmp_path / "single", [tmp_path / f"s{i}" for i in range(2)]
    assert main(["simulate", "A", "--out", str(single)] + FAST) == 0
    for i, folder in enumerate(shards):
        assert main(["simulate", "A", "--shard", f"{i}/2", "--out", str(folder)] + FAST) == 0
    combined = tmp_path / "combined"
    assert main(["combine", "--out", str(combined)] + [str(s) for s in shards]) == 0
    for name in ("runs.parquet", "log.parquet", "transitions.parquet"):
        assert (combined / name).read_bytes() == (single / name).read_bytes()


def _policy(path, states, case="A", kind="bernoulli"):
    doc = {"format": "swarmkit-policy", "version": 1, "case": case, "kind": kind, "states": states}
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    return str(path)


def _bad_inputs(tmp_path):
    malformed = tmp_path / "walls.txt"
    malformed.write_text("0 0 1\n", encoding="utf-8")
    a_states = [{"state": s, "p": [0.5]} for s in range(8)]
    return [
        (["simulate", "Q"], "unknown case 'Q'"),
        (
            ["simulate", "A", "--policy", _policy(tmp_path / "short.yaml", a_states[:7])],
            "case A expects 8",
        ),
        (
            [
                "simulate",
                "A",
                "--policy",
                _policy(tmp_path / "neg.yaml", [*a_states[:4], {"state": 4, "p": [-0.2]}, *a_states[5:]]),
            ],
            r"state 4 \(4 neighbours\): policy entries must be >= 0",
        ),
        (
            [
                "simulate",
                "A",
                "--policy",
                _policy(
                    tmp_path / "nan.yaml", [*a_states[:2], {"state": 2, "p": [float("nan")]}, *a_states[3:]]
                ),
            ],
            r"state 2 \(2 neighbours\): policy entries must be finite",
        ),
        (
            [
                "simulate",
                "A",
                "--policy",
                _policy(
                    tmp_path / "b1.yaml",
                    [{"state": s, "p": [0.125] * 8} for s in range(16)],
                    "B1",
                    "categorical",
                ),
            ],
            "policy is for case B1; expected a policy for case A",
        ),
        (["simulate", "A", "--arena", str(tmp_path / "missing.txt")], "missing.txt"),
        (["simulate", "A", "--arena", str(malformed)], "walls.txt"),
        (["simulate", "A", "--robots", "0"], "swarm size 0: expected at least 1 robot"),
        (["simulate", "A", "--robots", "0-5"], "swarm size 0"),
        (["simulate", "A", "--robots", "many"], "--robots 'many': expected a swarm size N or a range LO-HI"),
        (["simulate", "A", "--duration", "0"], "duration 0.0: expected a positive number of seconds"),
        (["simulate", "A", "--duration", "-5"], "duration -5.0"),
        (["simulate", "A", "--runs", "0"], "number of runs 0: expected an integer >= 1"),
        (["simulate", "A", "--shard", "2/2"], "shard 2/2"),
        (["simulate", "A", "--param", "bogus=1"], "unknown controller parameter"),
    ]


def test_bad_input_gives_one_line_exit_2_and_no_file(tmp_path, capsys):
    for argv, message in _bad_inputs(tmp_path):
        out = tmp_path / "out"
        rc = main([*argv, "--out", str(out), "--no-progress"])
        err = capsys.readouterr().err.strip().splitlines()
        assert rc == 2, argv
        assert len(err) == 1, (argv, err)
        assert err[0].startswith("swarmkit simulate: error: "), err
        assert re.search(message, err[0]), (message, err[0])
        assert _files(out) == [], argv


def test_unknown_option_exits_2(tmp_path, capsys):
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as exc:
        main(["simulate", "A", "--bogus", "1", "--out", str(out)])
    assert exc.value.code == 2
    assert "unrecognized arguments: --bogus 1" in capsys.readouterr().err
    assert _files(out) == []


def test_combine_errors_exit_2(tmp_path, capsys):
    shard = tmp_path / "s0"
    assert main(["simulate", "A", "--shard", "0/2", "--out", str(shard)] + FAST) == 0
    capsys.readouterr()
    out = tmp_path / "out"
    assert main(["combine", "--out", str(out), str(shard)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "shard(s) 1/2 missing" in err[0]
    assert _files(out) == []
    (shard / "log.parquet").write_bytes(b"garbage")
    assert main(["combine", "--out", str(out), str(shard)]) == 2
    assert "log.parquet: not a Parquet file" in capsys.readouterr().err
    assert _files(out) == []


def test_progress_bar_goes_to_stderr(tmp_path, capsys):
    out = tmp_path / "d"
    assert main(["simulate", "A", "--runs", "2", "--duration", "1", "--out", str(out)]) == 0
    captured = capsys.readouterr()
    assert captured.out == "" and "2/2" in captured.err
    assert np.isfinite(read_dataset(out).runs["fitness"]).all()
