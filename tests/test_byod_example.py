"""examples/byod end to end on its tiny setting: an external numpy simulator's logs imported as a data-only
case (swarmkit import), Model 1, S_des, Model 2, the PR-based policy, Table 2 and the pictures by the
``swarmkit`` commands, and the policy scored back in the external simulator against random policies."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import run_watched, scaled

ROOT = Path(__file__).resolve().parents[1]


def test_the_byod_example_runs_on_its_tiny_setting(tmp_path):
    out = tmp_path / "byod"
    done = run_watched(
        [sys.executable, str(ROOT / "examples" / "byod" / "run.py"), "--tiny", "--out", str(out)],
        budget_s=600,
        what="examples/byod/run.py --tiny",
        cwd=tmp_path,
    )
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    for name in ("train", "vs1", "vs2", "vs3"):
        assert (out / "data" / name / "transitions.parquet").is_file()
    for path in (
        "model1/model1.pt",
        "desired.json",
        "model2/model2.json",
        "policy_pr.yaml",
        "verification.md",
    ):
        assert (out / path).is_file(), path
    assert (out / "inspect" / "transition_graph.png").is_file()
    result = json.loads((out / "score.json").read_text())
    assert result["PR-based"]["n"] == result["Random"]["n"] == 6
    # Welch's t, p and df recomputed from the written means, stds and sizes by scipy (an independent oracle)
    from scipy import stats

    pr, rnd = result["PR-based"], result["Random"]
    oracle = stats.ttest_ind_from_stats(
        pr["mean"], pr["std"], pr["n"], rnd["mean"], rnd["std"], rnd["n"], equal_var=False
    )
    assert math.isfinite(result["welch_t"])
    assert result["welch_t"] == pytest.approx(float(oracle.statistic), rel=1e-9)
    assert result["welch_p"] == pytest.approx(float(oracle.pvalue), rel=1e-6, abs=1e-12)
    va, vb = pr["std"] ** 2 / pr["n"], rnd["std"] ** 2 / rnd["n"]
    df = (va + vb) ** 2 / (va**2 / (pr["n"] - 1) + vb**2 / (rnd["n"] - 1))
    assert result["welch_df"] == pytest.approx(df, rel=1e-9)
    assert len(result["policy"]) == 5
    assert "Welch's t (PR-based vs Random)" in done.stdout
    # The data-only case refuses to be simulated, with the one message (the CLI finds it by --case-module).
    sim = subprocess.run(
        [
            str(Path(sys.executable).with_name("swarmkit")),
            "--case-module",
            str(ROOT / "examples/byod/byod_case.py"),
        ]
        + ["simulate", "BYOD", "--out", str(tmp_path / "sim")],
        capture_output=True,
        text=True,
        check=False,
        timeout=scaled(300),
    )
    assert sim.returncode == 2
    assert sim.stderr.strip() == (
        "swarmkit simulate: error: case 'BYOD' is data-only (no controller): it cannot be simulated; "
        "import its runs with swarmkit import"
    )
    assert not (tmp_path / "sim").exists()
