"""The workflow's config checks, as functions: what ``snakemake`` runs at start-up, tested without it.

``workflow/rules/common.smk`` runs :func:`swarmkit.workflow_config.check_at_start_up`: the config validated
against the generated schema (its defaults filled in), then every name it refers to checked (cases,
controller parameters, per-case mappings, imports, arenas). Each bad config here must fail in one line per
problem, naming the key, what was expected and the value. (That the workflow wires them in before any job
runs: tests/test_workflow.py, dry runs.)
"""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from swarmkit.cases import CASES
from swarmkit.errors import SwarmkitError
from swarmkit.workflow_config import ConfigError, check_cases, validate_config
from swarmkit.workflow_config.problems import arena_problems, name_problems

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
        (lambda c: c["optimize"].update(populaton=20), "optimize.populaton", "did you mean 'population'?"),
        (lambda c: c["datasets"]["train"].update(runs="many"), "datasets.train.runs", "found 'many'"),
        (lambda c: c["datasets"]["train"].update(runs=0), "datasets.train.runs", "expected an integer >= 1"),
        (lambda c: c.update(root_seed=-1), "root_seed", "found -1"),
        (lambda c: c.update(evolutoin={"population": 8}), "evolutoin", "did you mean 'evolution'?"),
        (
            lambda c: c["datasets"]["vs4"].update(engine="pymnuk"),
            "datasets.vs4.engine",
            "did you mean 'pymunk'?",
        ),
        (lambda c: c["benchmark"].update(arena=5), "benchmark.arena", "a string or a mapping"),
        (lambda c: c["datasets"].pop("vs1"), "datasets.vs1", "missing; required"),
    ],
)
def test_a_schema_violation_is_one_line_naming_the_key_and_the_value(edit, key: str, needle: str) -> None:
    """One line per problem, no schema dump (snakemake's validate printed 1,289 lines for the typo)."""
    config = _tiny()
    edit(config)
    with pytest.raises(SwarmkitError) as err:
        validate_config(config)
    message = str(err.value)
    assert len(message.splitlines()) == 1, message
    assert message.startswith(f"config key {key!r}: ") and needle in message, message


def test_every_schema_violation_is_reported_at_once_one_line_each() -> None:
    config = _tiny()
    config["optimize"].update(method="exakt", population=0)
    config["datasets"]["train"]["enigne"] = "numba"
    with pytest.raises(ConfigError) as err:
        validate_config(config)
    assert [p.split(":")[0] for p in err.value.problems] == [
        "config key 'datasets.train.enigne'",
        "config key 'optimize.method'",
        "config key 'optimize.population'",
    ]
    assert len(str(err.value).splitlines()) == 3


@pytest.mark.parametrize(
    ("edit", "needle"),
    [
        (lambda c: c.update(cases=["A", "Z"]), "config key 'cases[1]': unknown case 'Z'"),
        (
            lambda c: c["case_overrides"].update(Q={"duration": 5}),
            "config key 'case_overrides.Q': unknown case",
        ),
        (
            lambda c: c["case_overrides"]["B1"].update(params={"decison_period": 41}),
            "config key 'case_overrides.B1.params.decison_period': unknown controller parameter of case B1 "
            "(did you mean 'decision_period'?)",
        ),
        (
            lambda c: c["evolution"].update(generations={"A": 2, "b1": 3}),
            "config key 'evolution.generations.b1': unknown case (did you mean 'B1'?)",
        ),
        (
            lambda c: c["online"].update(cases=["A", "Q"]),
            "config key 'online.cases[1]': unknown case 'Q'",
        ),
    ],
)
def test_a_config_the_case_modules_refuse_names_the_key(edit, needle: str) -> None:
    config = _tiny()
    edit(config)
    with pytest.raises(ValueError) as err:
        check_cases(validate_config(config), CASES)
    assert needle in str(err.value)
    assert len(str(err.value).splitlines()) == 1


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


@pytest.mark.parametrize(
    ("edit", "needle"),
    [
        (
            lambda c: c["datasets"]["train"].update(arena="square30"),
            "config key 'datasets.train.arena': unknown arena 'square30' (did you mean 'square20'?)",
        ),
        (
            lambda c: c["benchmark"].update(arena={"B1": "walls/none.txt"}),
            "config key 'benchmark.arena.B1': wall file 'walls/none.txt' does not exist",
        ),
        (
            lambda c: c["evolution"].update(arena="rnadom"),
            "config key 'evolution.arena': unknown arena 'rnadom'",
        ),
    ],
)
def test_an_arena_nothing_defines_is_one_line_before_any_job(edit, needle: str, tmp_path: Path) -> None:
    config = _tiny()
    edit(config)
    problems = arena_problems(validate_config(config), where=tmp_path)
    assert len(problems) == 1 and problems[0].startswith(needle), problems


def test_a_wall_file_is_read_at_start_up(tmp_path: Path) -> None:
    """A wall file the config names is checked as its job would read it: here, walls that do not close."""
    (tmp_path / "open.txt").write_text("0 0 1 0\n1 0 1 1\n1 1 0 1\n", encoding="utf-8")
    config = _tiny()
    config["datasets"]["vs3"]["arena"] = "open.txt"
    problems = arena_problems(validate_config(config), where=tmp_path)
    assert len(problems) == 1 and problems[0].startswith(
        "config key 'datasets.vs3.arena': wall file 'open.txt'"
    )
    square = "-2 -2 2 -2\n2 -2 2 2\n2 2 -2 2\n-2 2 -2 -2\n"
    (tmp_path / "open.txt").write_text(square, encoding="utf-8")
    assert arena_problems(validate_config(config), where=tmp_path) == []


def test_the_shipped_configs_name_nothing_unknown() -> None:
    for name in ("config.yaml", "test.yaml"):
        assert (
            name_problems(validate_config(yaml.safe_load((ROOT / "config" / name).read_text())), CASES) == []
        )


def test_each_problem_names_the_file_its_key_came_from(tmp_path: Path) -> None:
    """Layered as snakemake layers them: config/config.yaml, then the given file, key by key."""
    from swarmkit.workflow_config import merge_layers, read_layers
    from swarmkit.workflow_config.layers import origin_of

    (tmp_path / "config").mkdir()
    (tmp_path / "config" / "config.yaml").write_text((ROOT / "config/config.yaml").read_text())
    (tmp_path / "mine.yaml").write_text("evolutoin: {population: 8}\ndatasets: {train: {runs: 0}}\n")
    layers = read_layers(["mine.yaml"], base=tmp_path)
    merged, origins = merge_layers(layers)
    assert merged["datasets"]["train"] == {"runs": 0, "arena": "square20", "shards": 4}
    with pytest.raises(ConfigError) as err:
        validate_config(merged, origin=lambda path: origin_of(origins, path))
    assert err.value.problems == [
        "mine.yaml: config key 'datasets.train.runs': expected an integer >= 1; found 0",
        "mine.yaml: config key 'evolutoin': unknown key (did you mean 'evolution'?); expected one of "
        + ", ".join(yaml.safe_load((ROOT / "workflow/schemas/config.schema.yaml").read_text())["properties"]),
    ]


@pytest.mark.parametrize(
    ("argv", "only"),
    [
        (["snakemake", "--report"], True),
        (["snakemake", "--report", "r.html", "case_A"], True),
        (["snakemake", "--report=r.zip"], True),
        (["snakemake", "-j2", "--report", "r.html", "--report-after-run"], False),  # runs the jobs first
        (["snakemake", "-j2", "case_A"], False),
        (["snakemake", "--report-stylesheet", "s.css", "-j2"], False),
    ],
)
def test_a_report_only_process_is_told_from_its_arguments(argv: list[str], only: bool) -> None:
    from swarmkit.workflow_config import report_only

    assert report_only(argv) is only
