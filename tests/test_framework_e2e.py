"""The framework end to end for case A, through the CLI: simulation -> Model 1 -> S_des -> Model 2 -> PageRank
optimisation -> verification report -> benchmarks; the PR-optimised policy must beat random policies."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from swarmkit.cli import main
from swarmkit.errors import SwarmkitError
from swarmkit.evaluate.benchmark import final_fitness, read_benchmark, write_benchmark


def run(*argv: str) -> None:
    assert main(list(argv)) == 0, argv


@pytest.fixture(scope="module")
def pipeline(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("e2e")
    run(
        "simulate",
        "A",
        "--dataset",
        "train",
        "--runs",
        "60",
        "--seed",
        "11",
        "--no-progress",
        "--out",
        f"{d}/train",
    )
    run(
        "simulate",
        "A",
        "--dataset",
        "vs1",
        "--runs",
        "8",
        "--seed",
        "11",
        "--no-progress",
        "--out",
        f"{d}/vs1",
    )
    run(
        "train-model1",
        "--train",
        f"{d}/train",
        "--validate",
        f"{d}/vs1",
        "--names",
        "VS1",
        "--seed",
        "11",
        "--threads",
        "1",
        "--out",
        f"{d}/model1.pt",
    )
    run(
        "desired-states",
        "--model",
        f"{d}/model1.pt",
        "--train",
        f"{d}/train",
        "--query",
        "binary",
        "--out",
        f"{d}/desired.json",
    )
    run("model2", "--dataset", f"{d}/train", "--out", f"{d}/model2.json")
    run(
        "optimize",
        "--model2",
        f"{d}/model2.json",
        "--desired",
        f"{d}/desired.json",
        "--seed",
        "11",
        "--no-progress",
        "--out",
        f"{d}/policy.yaml",
    )
    run(
        "verify",
        "--model2",
        f"{d}/model2.json",
        "--policy",
        f"{d}/policy.yaml",
        "--desired",
        f"{d}/desired.json",
        "--out-md",
        f"{d}/verification.md",
        "--out-json",
        f"{d}/verification.json",
    )
    run(
        "benchmark",
        "A",
        "--policy",
        f"{d}/policy.yaml",
        "--series",
        "PR-based",
        "--runs",
        "30",
        "--seed",
        "5",
        "--no-progress",
        "--out",
        f"{d}/pr.parquet",
    )
    run(
        "benchmark",
        "A",
        "--policy",
        "random",
        "--random-policies",
        "30",
        "--runs",
        "1",
        "--seed",
        "5",
        "--no-progress",
        "--out",
        f"{d}/random.parquet",
    )
    return d


def test_verification_report_is_written(pipeline: Path) -> None:
    md = (pipeline / "verification.md").read_text()
    for row in ("| P 1 |", "| P 2.1 |", "| P 2.2 |"):
        assert row in md
    report = json.loads((pipeline / "verification.json").read_text())
    desired = json.loads((pipeline / "desired.json").read_text())["desired"]
    assert report["case"] == "A"
    assert report["desired"] == [s for s in desired if s not in report["unobserved"]]
    assert 0 not in report["desired"]  # no neighbours is never a desired state for aggregation
    assert {"proposition1", "proposition2", "deadlock"} <= set(report)


def test_pr_policy_beats_random_policies(pipeline: Path) -> None:
    pr = final_fitness(read_benchmark(pipeline / "pr.parquet"))
    rnd = final_fitness(read_benchmark(pipeline / "random.parquet"))
    assert len(pr) == 30 and len(rnd) == 30
    assert set(rnd["policy"]) == set(range(30))  # one run of each of 30 random policies
    assert pr.fitness.mean() > rnd.fitness.mean()


def test_benchmark_is_deterministic_and_depends_on_the_seed(pipeline: Path, tmp_path: Path) -> None:
    args = [
        "benchmark",
        "A",
        "--policy",
        str(pipeline / "policy.yaml"),
        "--series",
        "PR-based",
        "--runs",
        "3",
        "--duration",
        "20",
        "--no-progress",
    ]
    run(*args, "--seed", "5", "--out", f"{tmp_path}/a.parquet")
    run(*args, "--seed", "5", "--out", f"{tmp_path}/b.parquet")
    run(*args, "--seed", "6", "--out", f"{tmp_path}/c.parquet")
    assert (tmp_path / "a.parquet").read_bytes() == (tmp_path / "b.parquet").read_bytes()
    a, c = read_benchmark(tmp_path / "a.parquet"), read_benchmark(tmp_path / "c.parquet")
    assert not np.array_equal(a.fitness.to_numpy(), c.fitness.to_numpy())
    assert a.time.max() == pytest.approx(20.0)


def _benchmark_table(n_runs: int = 3) -> pd.DataFrame:
    """A small benchmark table in the writer's schema (two logged times per run)."""
    return pd.DataFrame(
        {
            "series": "PR-based",
            "policy": np.zeros(2 * n_runs, dtype=np.int32),
            "run": np.repeat(np.arange(n_runs, dtype=np.int32), 2),
            "n_robots": np.full(2 * n_runs, 30, dtype=np.int16),
            "time": np.tile(np.array([0.5, 1.0], dtype=np.float32), n_runs),
            "fitness": np.linspace(1.0, 2.0, 2 * n_runs),
        }
    )


def test_benchmark_reader_rejects_other_files(tmp_path: Path) -> None:
    """A table of the benchmark's properties: small synthetic tables, no pipeline."""
    other = tmp_path / "runs.parquet"
    pd.DataFrame({"run": [0, 1], "fitness": [1.0, 2.0]}).to_parquet(other)
    with pytest.raises(SwarmkitError, match="not a swarmkit benchmark"):
        read_benchmark(other)
    with pytest.raises(SwarmkitError, match="no such benchmark"):
        read_benchmark(tmp_path / "missing.parquet")
    good = write_benchmark(tmp_path / "good.parquet", _benchmark_table())
    back = read_benchmark(good)
    np.testing.assert_array_equal(back["fitness"], _benchmark_table()["fitness"])
    with pytest.raises(SwarmkitError, match="schema"):
        write_benchmark(tmp_path / "bad.parquet", back.drop(columns=["fitness"]))
    assert not (tmp_path / "bad.parquet").exists()


def test_benchmark_cli_rejects_a_policy_of_another_case(tmp_path: Path, capsys) -> None:
    from swarmkit.cases import get_case
    from swarmkit.policy import Policy, write_policy

    a = get_case("A")
    write_policy(tmp_path / "policy.yaml", Policy("A", np.full((a.n_states, a.n_actions), 0.5)))
    code = main(
        [
            "benchmark",
            "B1",
            "--policy",
            str(tmp_path / "policy.yaml"),
            "--runs",
            "1",
            "--no-progress",
            "--out",
            f"{tmp_path}/x.parquet",
        ]
    )
    assert code == 2
    assert "B1" in capsys.readouterr().err
    assert not (tmp_path / "x.parquet").exists()
