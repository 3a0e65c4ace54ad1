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


def test_an_imported_training_set_without_actions_is_said_at_start_up(tmp_path):
    """import_warnings (printed by common.smk before any job): one line for a training table without an
    action column (CSV, gzipped CSV or Parquet: read from its header) and without decisions or counts; none
    where the table has actions, where decisions or counts are given, for a validation set (Model 2 reads
    the training set only), or for a missing table (its import job names that)."""
    import gzip

    import pandas as pd

    from swarmkit.workflow_config import import_warnings

    frame = pd.DataFrame({"run_id": [0], "time": [1.0], "robot": [0], "state": [0], "fitness": [1.0]})
    frame.to_csv(tmp_path / "plain.csv", index=False)
    frame.to_parquet(tmp_path / "plain.parquet", index=False)
    with gzip.open(tmp_path / "plain.csv.gz", "wt") as fh:
        frame.to_csv(fh, index=False)
    frame.assign(action=0).to_csv(tmp_path / "acting.csv", index=False)
    vs = {d: str(tmp_path / "plain.csv") for d in ("vs1", "vs2", "vs3")}

    def warned(train):
        return import_warnings(_config(imports={"Toy": {"train": train, **vs}}))

    for name in ("plain.csv", "plain.csv.gz", "plain.parquet"):
        (line,) = warned(str(tmp_path / name))
        assert line.startswith(
            f"warning: config key 'imports.Toy.train': {tmp_path / name} has no action column, and no "
            "decisions or transition counts were given"
        )
        assert line.endswith(
            "the model2 job of case Toy will stop: add `transitions: FILE` (counts) or `decisions: FILE` to "
            f"config key 'imports.Toy.train' (a mapping with `table: {tmp_path / name}`; docs/formats.md)"
        )
    assert warned(str(tmp_path / "acting.csv")) == []
    assert warned({"table": str(tmp_path / "plain.csv"), "transitions": "counts.csv"}) == []
    assert warned({"table": str(tmp_path / "plain.csv"), "decisions": "decisions.csv"}) == []
    assert warned(str(tmp_path / "missing.csv")) == []


def test_a_dry_run_imports_the_data_only_case_and_simulates_nothing_for_it(tmp_path):
    import yaml

    imports = {"Toy": {d: str(tmp_path / f"{d}.csv") for d in DATASETS}}
    for path in imports["Toy"].values():
        Path(path).write_text("run_id,time,robot,state,action,fitness\n0,1,0,0,0,1.0\n")
    Path(imports["Toy"]["train"]).write_text("run_id,time,robot,state,fitness\n0,1,0,0,1.0\n")  # no actions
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
    # the training table has no action column: said at start-up, before the first job
    warning = (
        f"warning: config key 'imports.Toy.train': {imports['Toy']['train']} has no action column, and no "
        "decisions or transition counts were given: the dataset will have no transitions, and Model 2"
    )
    assert warning in done.stderr
    assert "the model2 job of case Toy will stop: add `transitions: FILE` (counts)" in done.stderr
    assert "imports.Toy.vs1" not in done.stderr  # Model 2 reads the training set only
    plan = subprocess.run(  # stdout and stderr in one stream, in the order they were written
        [str(snakemake), "standalone", "-n", "-s", str(ROOT / "Snakefile"), "--directory", str(tmp_path)]
        + ["--configfile", str(tmp_path / "c.yaml")],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        env={**os.environ, ENV_VAR: str(TOY_MODULE)},
        timeout=scaled(600),
        check=False,
    ).stdout
    assert 0 <= plan.find(warning) < plan.find("rule ")
    # Toy is not built in: its check-case job comes first, and its imports wait for it
    assert "rule check_case" in plan and "results/Toy/check_case.txt" in plan
    toy = [
        line for line in plan.splitlines() if line.strip().startswith("output:") and "results/Toy/" in line
    ]
    assert any("results/Toy/data/train/runs.parquet" in line for line in toy)
    assert not any("/benchmark/" in line or "/evolution/" in line or "shards" in line for line in toy)
    assert "rule import_dataset" in plan
    assert plan.count("rule import_dataset") == 4  # Toy's four datasets; A's are simulated
