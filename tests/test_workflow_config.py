"""The workflow's config checks, as functions: what ``snakemake`` runs at start-up, tested without it.

``workflow/rules/common.smk`` validates the config against the generated schema (filling its defaults) and
then calls :func:`swarmkit.workflow_config.check_cases`; each bad config here must fail naming the key and
the value. (That the workflow wires them in before any job runs: tests/test_workflow.py, one snakemake run.)
"""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from swarmkit.cases import CASES
from swarmkit.errors import SwarmkitError
from swarmkit.workflow_config import check_cases, validate_config

ROOT = Path(__file__).resolve().parents[1]


def _tiny() -> dict:
    return yaml.safe_load((ROOT / "config/test.yaml").read_text())


def test_the_shipped_configs_pass() -> None:
    for name in ("config.yaml", "test.yaml"):
        config = validate_config(yaml.safe_load((ROOT / "config" / name).read_text()))
        check_cases(config, CASES)
        assert config["optimize"]["population"] >= 1  # a default filled in where the file says nothing


@pytest.mark.parametrize(
    ("edit", "key", "needle"),
    [
        (lambda c: c["optimize"].update(populaton=20), "optimize", "populaton"),
        (lambda c: c["datasets"]["train"].update(runs="many"), "datasets.train.runs", "many"),
        (lambda c: c["datasets"]["train"].update(runs=0), "datasets.train.runs", "0"),
        (lambda c: c.update(root_seed=-1), "root_seed", "-1"),
    ],
)
def test_a_schema_violation_names_the_key_and_the_value(edit, key: str, needle: str) -> None:
    config = _tiny()
    edit(config)
    with pytest.raises(SwarmkitError, match=rf"config key {key}\b") as err:
        validate_config(config)
    assert needle in str(err.value)


@pytest.mark.parametrize(
    ("edit", "needle"),
    [
        (lambda c: c.update(cases=["A", "Z"]), "config key 'cases': unknown case(s) Z"),
        (
            lambda c: c["case_overrides"].update(Q={"duration": 5}),
            "config key 'case_overrides.Q': unknown case",
        ),
        (
            lambda c: c["case_overrides"]["B1"].update(params={"decison_period": 41}),
            "config key 'case_overrides.B1.params'",
        ),
        (
            lambda c: c["online"].update(cases=["A", "Q"]),
            "config key 'online.cases': unknown case(s) Q",
        ),
    ],
)
def test_a_config_the_case_modules_refuse_names_the_key(edit, needle: str) -> None:
    config = _tiny()
    edit(config)
    with pytest.raises(ValueError) as err:
        check_cases(validate_config(config), CASES)
    assert needle in str(err.value)
    if "params" in needle:
        assert "decison_period" in str(err.value)


def test_unknown_case_says_how_to_add_one() -> None:
    config = _tiny()
    config["cases"] = ["A", "E"]
    with pytest.raises(ValueError, match="add its module to case_modules"):
        check_cases(validate_config(config), CASES)


def test_a_per_case_mapping_may_leave_cases_out() -> None:
    """A case a per-case mapping leaves out takes the schema's default for it, else its case module's value
    (else the step's own default: the setting is left out of the rule)."""
    from swarmkit.workflow_config import config_value

    config = _tiny()
    config.setdefault("inspect", {})["threshold"] = {"A": 0.03}
    config["evolution"]["generations"] = {"A": 2}
    config["benchmark"]["arena"] = {"B1": "square10"}
    config = validate_config(config)
    check_cases(config, CASES)
    assert config_value(config, "inspect.threshold.{case}", case="A") == 0.03
    assert config_value(config, "inspect.threshold.{case}", case="C") == 0.05  # the schema's default for C
    assert config_value(config, "evolution.generations.{case}", case="A") == 2
    assert config_value(config, "evolution.generations.{case}", case="B2") is None  # the step: the case's
    assert config_value(config, "benchmark.arena.{case}", case="B1") == "square10"
    assert config_value(config, "benchmark.arena.{case}", case="A") == "square20"  # CaseStudy.benchmark_arena
    del config["benchmark"]["arena"]
    assert config_value(config, "benchmark.arena.{case}", case="C") == "square20"


def test_cross_case_partners_share_the_state_space() -> None:
    from swarmkit.workflow_config import cross_case_partners

    assert cross_case_partners(["A", "B1", "B2", "C"], CASES) == {"B1": "B2", "B2": "B1"}
    assert cross_case_partners(["A", "B1", "C"], CASES) == {}


def test_the_workflow_records_the_command_that_runs_it(monkeypatch) -> None:
    """The reproduction report's header: the real invocation, not a fixed 'snakemake -j2 ...'."""
    from swarmkit.workflow_config import COMMAND_VAR, export_workflow_command

    monkeypatch.setenv(COMMAND_VAR, "")
    argv = ["/venv/bin/snakemake", "-j1", "standalone", "--configfile", "my config.yaml"]
    assert export_workflow_command(argv) == "snakemake -j1 standalone --configfile 'my config.yaml'"
    import os

    assert os.environ[COMMAND_VAR] == "snakemake -j1 standalone --configfile 'my config.yaml'"
