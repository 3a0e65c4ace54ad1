"""The statistics gate's decision rules (scripts/same_statistics.py) on constructed inputs, and the wrapper's
refusals (scripts/same-statistics.sh): no simulation runs here."""

from __future__ import annotations

import argparse
import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import scaled

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("same_statistics", ROOT / "scripts" / "same_statistics.py")
assert _spec is not None and _spec.loader is not None
gate = importlib.util.module_from_spec(_spec)
sys.modules["same_statistics"] = gate  # dataclasses look their module up
_spec.loader.exec_module(gate)


def test_means_agree_identical_and_within_and_beyond_three_se():
    rng = np.random.default_rng(1)
    a = rng.normal(1.0, 0.2, 500)
    ok, diff, bound = gate.means_agree(a, a.copy())
    assert ok and diff == 0.0 and bound > 0
    se = np.hypot(a.std(ddof=1) / np.sqrt(a.size), a.std(ddof=1) / np.sqrt(a.size))
    assert gate.means_agree(a, a + 2.5 * se)[0]  # a shift of 2.5 SE of the difference: within
    ok, diff, bound = gate.means_agree(a, a + 3.5 * se)  # 3.5 SE: beyond
    assert not ok and diff == pytest.approx(3.5 * se) and bound == pytest.approx(3 * se)


def test_mean_se_refuses_nothing():
    with pytest.raises(ValueError):
        gate.mean_se([])
    assert gate.mean_se([2.0]) == (2.0, 0.0)


def test_same_policy_against_the_null_spread():
    assert gate.regret(0.5, 0.5) == 0.0
    assert gate.regret(0.45, 0.5) == pytest.approx(0.1)
    assert gate.regret(0.6, 0.5) == 0.0  # no negative regret
    with pytest.raises(ValueError):
        gate.regret(0.1, 0.0)
    ok, worst, bound = gate.same_policy([0.0, 0.0], [0.03, 0.01])
    assert ok and worst == 0.0 and bound == pytest.approx(0.04)
    assert gate.same_policy([0.035, 0.0], [0.03, 0.01])[0]  # within the null plus the tolerance
    ok, worst, _ = gate.same_policy([0.01, 0.2], [0.03, 0.01])  # 20 % of F_pr lost: another policy
    assert not ok and worst == 0.2
    assert not gate.same_policy([0.02], [])[0]  # no null: the tolerance alone


def test_relative_shift():
    assert gate.relative_shift(0.5, 0.5) == 0.0
    assert gate.relative_shift(0.61, 0.5) == pytest.approx(0.22)
    assert gate.relative_shift(0.4, 0.5) == pytest.approx(0.2)
    with pytest.raises(ValueError):
        gate.relative_shift(0.4, 0.0)


def test_r_agree():
    assert gate.r_agree(0.93, 0.94)[0]
    ok, d = gate.r_agree(0.93, 0.96)
    assert not ok and d == pytest.approx(0.03)


def test_curves_agree_and_the_envelope():
    rng = np.random.default_rng(2)
    base = np.cumsum(rng.uniform(0, 0.05, 20)) + 1.0
    a = base + rng.normal(0, 0.03, (3, 20))
    assert gate.curves_agree(a, a.copy()) == (True, 1.0)
    assert gate.envelope_share(a, a.copy()) == 1.0
    b = base + rng.normal(0, 0.03, (3, 20))
    assert gate.curves_agree(a, b)[0]  # same law, other draws
    ok, p = gate.curves_agree(a, b + 0.5)  # every generation 0.5 higher: a climb of another engine
    assert not ok and p < gate.CURVE_ALPHA
    assert gate.envelope_share(a, b + 0.5) == 0.0
    with pytest.raises(ValueError, match="generations"):
        gate.curves_agree(a, b[:, :10])


def test_parse_cases():
    assert gate.parse_cases("A, B1") == ["A", "B1"]
    with pytest.raises(argparse.ArgumentTypeError, match="X"):
        gate.parse_cases("A,X")


def test_write_table_markdown_csv_json(tmp_path):
    rows = [
        gate.Row("A", "1 random", "1.0 ± 0.1", "1.1 ± 0.1", "abs Δ 0.1", "≤ 3 SE 0.42", "PASS"),
        gate.Row("A", "4 S_des", "[1, 2]", "[1]", "equal sets", "equal", "FAIL"),
    ]
    text = gate.write_table(rows, tmp_path)
    lines = text.splitlines()
    assert all(line.count("|") == 8 for line in lines)  # 7 columns: no value breaks the table
    assert json.loads((tmp_path / "rows.json").read_text())[1]["verdict"] == "FAIL"
    assert (tmp_path / "rows.csv").read_text(encoding="utf-8").splitlines()[0].startswith("case,row,before")
    assert not list(tmp_path.glob("*.tmp"))


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["no-such-revision-xyz"], "is not a git revision"),
        (["HEAD", "--cases", "A,X"], "--cases 'A,X'"),
        (["HEAD", "--after-env", "novalue"], "--after-env needs KEY=VALUE"),
        (["HEAD", "--runs", "many"], "--runs needs a whole number"),
        (["HEAD", "--frobnicate"], "unknown option '--frobnicate'"),
    ],
)
def test_wrapper_refuses_before_any_work(args, message):
    r = subprocess.run(
        [str(ROOT / "scripts" / "same-statistics.sh"), *args],
        capture_output=True,
        text=True,
        timeout=scaled(60),
    )
    assert r.returncode == 2
    assert message in r.stderr


def test_wrapper_refuses_a_work_folder_of_another_revision(tmp_path):
    (tmp_path / "before.rev").write_text("0" * 40 + "\n")
    r = subprocess.run(
        [str(ROOT / "scripts" / "same-statistics.sh"), "HEAD", "--work", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=scaled(60),
    )
    assert r.returncode == 2
    assert "holds the products of 0000" in r.stderr
    assert not (tmp_path / "rev").exists()
