"""The workflow starts a data-only case from imported tables (workflow/rules/import.smk, config key
``imports``): the start-up checks, and a dry run whose jobs import instead of simulate and leave out the
steps that need a simulator."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import case_registry_restored, scaled

from swarmkit.cases import ENV_VAR, get_case
from swarmkit.errors import SwarmkitError
from swarmkit.workflow_config import check_imports, import_table, validate_config

ROOT = Path(__file__).resolve().parents[1]
TOY_MODULE = ROOT / "tests" / "cases" / "case_toy.py"
DATASETS = {
    "train": {"runs": 2, "arena": "square20"},
    "vs1": {"runs": 1, "arena": "square20"},
    "vs2": {"runs": 1, "arena": "square10"},
    "vs3": {"runs": 1, "arena": "random"},
}


@pytest.fixture(autouse=True)
def toy_cases(monkeypatch):
    """The test's data-only cases, found through SWARMKIT_CASE_MODULES; gone from the registry afterwards."""
    with case_registry_restored():
        monkeypatch.setenv(ENV_VAR, str(TOY_MODULE))
        yield


def _config(**extra):
    base = {"root_seed": 1, "cases": ["Toy", "A"], "datasets": DATASETS, "inspect": {"threshold": 0.01}}
    return validate_config({**base, **extra})


def _known():
    return {name: get_case(name) for name in ("A", "Toy")}


def test_imports_are_validated_and_checked_at_start_up():
    tables = {
        "train": "t.csv",
        "vs1": "v1.csv",
        "vs2": {"table": "v2.csv", "decisions": "d.csv"},
        "vs3": "v3.csv",
    }
    config = _config(imports={"Toy": tables})
    check_imports(config, _known())
    assert import_table(config, "Toy", "vs2") == "v2.csv"
    assert import_table(config, "Toy", "vs2", "decisions") == "d.csv"
    assert import_table(config, "Toy", "train", "decisions") is None
    with pytest.raises(SwarmkitError, match="config key 'imports.Toy.vs3': missing; required"):
        _config(imports={"Toy": {k: v for k, v in tables.items() if k != "vs3"}})
    with pytest.raises(
        ValueError, match="config key 'imports': no datasets for case Toy: case 'Toy' is data-only"
    ):
        check_imports(_config(), _known())
    with pytest.raises(ValueError, match="config key 'imports.B1': case B1 is not in 'cases'"):
        check_imports(_config(imports={"Toy": tables, "B1": tables}), _known())


def test_a_dry_run_imports_the_data_only_case_and_simulates_nothing_for_it(tmp_path):
    import yaml

    imports = {"Toy": {d: str(tmp_path / f"{d}.csv") for d in DATASETS}}
    for path in imports["Toy"].values():
        Path(path).write_text("run_id,time,robot,state,action,fitness\n0,1,0,0,0,1.0\n")
    config = {"root_seed": 1, "cases": ["Toy", "A"], "datasets": DATASETS, "inspect": {"threshold": 0.01}}
    (tmp_path / "c.yaml").write_text(yaml.safe_dump({**config, "imports": imports}))
    snakemake = Path(sys.executable).with_name("snakemake")
    done = subprocess.run(
        [
            str(snakemake),
            "-n",
            "--quiet",
            "rules",
            "-s",
            str(ROOT / "Snakefile"),
            "--directory",
            str(tmp_path),
        ]
        + ["--configfile", str(tmp_path / "c.yaml")],
        capture_output=True,
        text=True,
        env={**os.environ, ENV_VAR: str(TOY_MODULE)},
        timeout=scaled(600),
        check=False,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    out = done.stdout + done.stderr
    assert "case Toy is data-only (datasets imported): no benchmarks, evolutions" in out
    plan = subprocess.run(
        [str(snakemake), "standalone", "-n", "-s", str(ROOT / "Snakefile"), "--directory", str(tmp_path)]
        + ["--configfile", str(tmp_path / "c.yaml")],
        capture_output=True,
        text=True,
        env={**os.environ, ENV_VAR: str(TOY_MODULE)},
        timeout=scaled(600),
        check=False,
    ).stdout
    toy = [
        line for line in plan.splitlines() if line.strip().startswith("output:") and "results/Toy/" in line
    ]
    assert any("results/Toy/data/train/runs.parquet" in line for line in toy)
    assert not any("/benchmark/" in line or "/evolution/" in line or "shards" in line for line in toy)
    assert "rule import_dataset" in plan
    assert plan.count("rule import_dataset") == 4  # Toy's four datasets; A's are simulated
