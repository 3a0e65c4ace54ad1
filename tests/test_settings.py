"""Settings are the one declaration: the config schema is generated from the steps' ``Settings``
(``swarmkit config-schema``, :mod:`swarmkit.workflow_config`), the validated config gives every setting its
``Settings`` default, and a rule's arguments (:func:`swarmkit.workflow_config.step_argv`) parse back, with the
command's own options, into the values the config holds.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib
import pkgutil
from pathlib import Path

import pytest
import yaml

import swarmkit.steps
from swarmkit import workflow_config as wc
from swarmkit.cases import get_case
from swarmkit.errors import SwarmkitError
from swarmkit.settings import add_settings_arguments, meta_of, setting, settings_from_args

ROOT = Path(__file__).resolve().parents[1]
CLASSES = wc.settings_classes()
#: A config with only what has no default, for the defaults below.
MINIMAL = {
    "root_seed": 3,
    "cases": ["A", "C"],
    "datasets": {name: {"runs": 4, "arena": "square20"} for name in ("train", "vs1", "vs2", "vs3")},
    "online": {"cases": ["A"], "threads": 1},  # the section has no default: absent, no Fig. 12
}


def _ids(cls: type) -> str:
    return f"{cls.__module__.rsplit('.', 1)[1]}.{cls.__name__}"


def test_committed_schema_is_the_generated_one() -> None:
    committed = (ROOT / wc.SCHEMA_PATH).read_text(encoding="utf-8")
    assert committed == wc.schema_text(), (
        f"{wc.SCHEMA_PATH} is stale: regenerate it with `swarmkit config-schema --out {wc.SCHEMA_PATH}`"
    )


def test_generated_schema_is_a_json_schema() -> None:
    from jsonschema import Draft202012Validator

    Draft202012Validator.check_schema(wc.config_schema())


def test_every_steps_module_declares_settings() -> None:
    names = [m.name for m in pkgutil.iter_modules(swarmkit.steps.__path__)]
    modules = {importlib.import_module(f"swarmkit.steps.{n}").__name__ for n in names}
    found = {vars(importlib.import_module(m)).get("Settings") for m in modules}
    assert None not in found, "a steps module without a Settings class"
    assert found <= set(CLASSES)


@pytest.mark.parametrize("cls", [c for c in CLASSES if wc.option_flags(c)], ids=_ids)
def test_the_validated_config_gives_every_setting_its_default(cls: type) -> None:
    """A config that sets nothing but the required keys: each setting reads its Settings default (the case
    module's for what a case module holds; None where the default is None)."""
    config = wc.validate_config(MINIMAL)
    for f in dataclasses.fields(cls):
        path = meta_of(f)["config"]
        if (
            path is None
            or path == "root_seed"
            or path.startswith("datasets.{dataset}.")
            and path.endswith((".runs", ".arena"))
        ):
            continue
        for case in ("A", "C"):
            got = wc.config_value(config, path, case=case, dataset="vs1")
            if path.startswith("case_overrides.{case}."):
                want = getattr(get_case(case), path.rsplit(".", 1)[1])
            elif path == "inspect.threshold.{case}":
                want = getattr(importlib.import_module("swarmkit.steps.inspect").Thresholds(), case)
            elif path == "benchmark.arena.{case}":  # a per-case setting that the case module holds
                want = get_case(case).benchmark_arena
            else:
                want = f.default
            assert got == (list(want) if isinstance(want, tuple) else want), (path, case)


def test_config_yaml_holds_only_values_that_differ_from_a_default() -> None:
    """Every leaf of config/config.yaml that has a schema default differs from it (a copy of a default is a
    second declaration); what the workflow needs to see stays (the ``evolution`` section's presence)."""
    schema = wc.config_schema()
    config = yaml.safe_load((ROOT / "config/config.yaml").read_text())

    def node_at(path: list[str]) -> dict:
        node: dict = schema
        for key in path:
            while "$ref" in node:
                node = schema["$defs"][node["$ref"].rsplit("/", 1)[1]]
            props = node.get("properties", {})
            node = props[key] if key in props else node.get("additionalProperties", {})
        while isinstance(node, dict) and "$ref" in node:
            node = schema["$defs"][node["$ref"].rsplit("/", 1)[1]]
        return node

    copies = []

    def walk(value: object, path: list[str]) -> None:
        node = node_at(path) if path else schema
        if isinstance(value, dict) and value and "oneOf" not in node:
            for key, sub in value.items():
                walk(sub, [*path, key])
        elif "default" in node and node["default"] == value and value != {}:
            copies.append(".".join(path))

    walk(config, [])
    assert not copies, f"config/config.yaml repeats schema defaults: {copies}"


@pytest.mark.parametrize("config_file", ["config/config.yaml", "config/test.yaml"])
@pytest.mark.parametrize("cls", [c for c in CLASSES if wc.option_flags(c)], ids=_ids)
def test_rule_arguments_parse_back_into_the_config_values(config_file: str, cls: type) -> None:
    """step_argv (the rules' arguments) with the command's options: the Settings hold the config's values."""
    paths = ["config/config.yaml"] + ([config_file] if config_file != "config/config.yaml" else [])
    config = wc.load_config([ROOT / p for p in paths])
    case, dataset = config["cases"][-1], "train"
    values = wc.step_values(cls, config, case=case, dataset=dataset)
    parser = argparse.ArgumentParser(exit_on_error=False)
    add_settings_arguments(parser, cls)
    args = parser.parse_args(wc.step_argv(cls, config, case=case, dataset=dataset))
    parsed = settings_from_args(cls, args)
    for name, value in values.items():
        want = getattr(cls(), name) if value is None else value
        got = getattr(parsed, name)
        assert (list(got) if isinstance(got, tuple) else got) == (
            list(want) if isinstance(want, tuple) else want
        ), (name, got, want)


def test_per_case_values_are_one_number_or_a_mapping_naming_the_case() -> None:
    config = wc.validate_config({**MINIMAL, "evolution": {"generations": {"A": 7, "C": 9}}})
    assert wc.config_value(config, "evolution.generations.{case}", case="C") == 9
    config = wc.validate_config({**MINIMAL, "evolution": {"generations": 4}})
    assert wc.config_value(config, "evolution.generations.{case}", case="C") == 4
    config = wc.validate_config({**MINIMAL, "evolution": {"generations": {"A": 7}}})
    assert wc.config_value(config, "evolution.generations.{case}", case="C") is None  # the case module's
    with pytest.raises(SwarmkitError, match="evolution.generations"):
        wc.validate_config({**MINIMAL, "evolution": {"generations": 0}})


def test_a_bad_config_is_rejected_naming_the_key() -> None:
    with pytest.raises(SwarmkitError, match="optimize.*populaton"):
        wc.validate_config({**MINIMAL, "optimize": {"populaton": 20}})
    with pytest.raises(SwarmkitError, match="model1.lr"):
        wc.validate_config({**MINIMAL, "model1": {"lr": 0}})
    with pytest.raises(SwarmkitError, match="evolution.robots"):
        wc.validate_config({**MINIMAL, "evolution": {"robots": [10]}})


def test_a_range_is_declared_once_for_the_schema_and_the_dataclass() -> None:
    """EvolutionSettings validates itself with the same bounds the schema has (check_settings)."""
    from swarmkit.evolution.settings import EvolutionSettings

    for f in dataclasses.fields(EvolutionSettings):
        meta = meta_of(f)
        if meta["config"] is None or meta["minimum"] is None or meta["config"].startswith("case_overrides"):
            continue
        low = meta["minimum"] - 1
        bad = (low, low) if isinstance(f.default, tuple) else low
        with pytest.raises(SwarmkitError, match=f.name):
            EvolutionSettings(**{f.name: bad})
        key = meta["config"].removesuffix(".{case}").split(".")
        value: object = list(bad) if isinstance(bad, tuple) else bad
        for k in reversed(key[1:]):
            value = {k: value}
        with pytest.raises(SwarmkitError, match=".".join(key)):
            wc.validate_config({**MINIMAL, key[0]: value})


# --------------------------------------------------------------------------- the generator's own checks
@dataclasses.dataclass(frozen=True)
class _One:
    epochs: int = setting(10, "passes", config="model1.epochs", minimum=1)


@dataclasses.dataclass(frozen=True)
class _Other:
    epochs: int = setting(5, "passes", config="model1.epochs", minimum=1)


def test_a_setting_declared_twice_must_agree() -> None:
    wc.config_schema([*CLASSES, _One])  # model1.epochs as steps.model1 declares it (but its help)
    with pytest.raises(SwarmkitError, match="model1.epochs.*declared twice"):
        wc.config_schema([*CLASSES, _Other])


def test_the_skeleton_cannot_hold_a_default_or_describe_a_missing_setting(monkeypatch) -> None:
    skeleton = yaml.safe_load(wc.SKELETON)
    skeleton["properties"]["benchmark"]["properties"]["runs"] = {"default": 7}
    monkeypatch.setattr(wc.schema, "SKELETON", yaml.safe_dump(skeleton))  # where config_schema reads it
    with pytest.raises(SwarmkitError, match="benchmark.runs.*holds default"):
        wc.config_schema()
    del skeleton["properties"]["benchmark"]["properties"]["runs"]
    skeleton["properties"]["benchmark"]["properties"]["runz"] = {"description": "a typo"}
    monkeypatch.setattr(wc.schema, "SKELETON", yaml.safe_dump(skeleton))  # where config_schema reads it
    with pytest.raises(SwarmkitError, match="benchmark.runz.*no Settings field"):
        wc.config_schema()


def test_config_schema_command_writes_and_checks(tmp_path, capsys) -> None:
    from swarmkit.cli import main

    out = tmp_path / "schema.yaml"
    assert main(["config-schema", "--out", str(out)]) == 0
    assert out.read_text() == wc.schema_text()
    assert main(["config-schema", "--out", str(out), "--check"]) == 0
    out.write_text(out.read_text() + "# edited\n")
    assert main(["config-schema", "--out", str(out), "--check"]) == 1
    assert "swarmkit config-schema --out" in capsys.readouterr().err
