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
            lambda c: c.setdefault("inspect", {}).update(threshold={"A": 0.01}),
            "config key 'inspect.threshold': no value for case(s) B1, B2, C",
        ),
        (
            lambda c: c["evolution"].update(generations={"A": 2, "B1": 2}),
            "config key 'evolution.generations': no value for case(s) B2, C",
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
