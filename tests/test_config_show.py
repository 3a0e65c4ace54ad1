"""``swarmkit config show``: the merged config a run reads, each value marked with where it came from, layered
as snakemake layers a ``--configfile`` on config/config.yaml (key by key, not replacing it)."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from swarmkit.cli import main

ROOT = Path(__file__).resolve().parents[1]


def _rows(out: str) -> dict[str, tuple[str, str]]:
    """``{key: (value, origin)}`` of the output's value lines."""
    rows = {}
    for line in out.splitlines():
        if line.startswith("#"):
            continue
        body, _, origin = line.rpartition("  # ")
        key, _, value = body.partition(": ")
        rows[key] = (value.strip(), origin)
    return rows


@pytest.fixture
def workdir(tmp_path: Path, monkeypatch) -> Path:
    (tmp_path / "config").mkdir()
    (tmp_path / "config" / "config.yaml").write_text((ROOT / "config/config.yaml").read_text())
    mine = {"root_seed": 3, "cases": ["A"], "datasets": {"train": {"runs": 10, "arena": "square20"}}}
    mine["case_overrides"] = {"A": {"duration": 30}}
    (tmp_path / "mine.yaml").write_text(yaml.safe_dump(mine))
    monkeypatch.chdir(tmp_path)
    return tmp_path


def test_each_value_is_marked_with_its_source(workdir: Path, capsys) -> None:
    assert main(["config", "show", "--configfile", "mine.yaml"]) == 0
    out = capsys.readouterr().out
    rows = _rows(out)
    assert "config/config.yaml, then mine.yaml" in out.splitlines()[0]
    assert rows["root_seed"] == ("3", "mine.yaml")
    assert rows["datasets.train.runs"] == ("10", "mine.yaml")
    # What the user's file leaves out of a mapping comes from config/config.yaml: the layering of issue 34.
    assert rows["datasets.train.shards"] == ("4", "config/config.yaml")
    assert rows["datasets.vs4.engine"] == ("pymunk", "config/config.yaml")
    assert rows["desired.query"] == ("mixture", "config/config.yaml")
    assert rows["datasets.vs1.engine"] == ("numba", "default")
    assert rows["model1.epochs"][1] == "default"
    assert rows["case_overrides.A.duration"] == ("30", "mine.yaml")
    assert rows["case_overrides.A.train_max_robots"] == ("30", "case A's module")
    assert rows["benchmark.arena.A"] == ("square20", "case A's module")
    assert rows["evolution.generations.A"] == ("100", "case A's module")
    assert not any(k.startswith("case_overrides.B1") for k in rows)  # only the configured cases


def test_a_config_the_workflow_refuses_is_refused_one_line_each(workdir: Path, capsys) -> None:
    (workdir / "bad.yaml").write_text("evolutoin: {population: 8}\ndatasets: {vs2: {arena: square11}}\n")
    assert main(["config", "show", "--configfile", "bad.yaml"]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err == [
        "swarmkit config: error: bad.yaml: config key 'evolutoin': unknown key (did you mean 'evolution'?); "
        + err[0].partition("; ")[2],
    ], err
    (workdir / "bad.yaml").write_text("datasets: {vs2: {arena: square11}}\n")
    assert main(["config", "show", "--configfile", "bad.yaml"]) == 2
    assert capsys.readouterr().err.splitlines() == [
        "swarmkit config: error: bad.yaml: config key 'datasets.vs2.arena': unknown arena 'square11' "
        "(did you mean 'square10'?); expected one of square20, square10, random or the path of a wall file "
        "(docs/arenas.md)"
    ]


def test_without_config_yaml_a_given_file_is_the_whole_config(tmp_path: Path, monkeypatch, capsys) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(["config", "show"]) == 2
    assert "config/config.yaml: does not exist; pass --configfile FILE" in capsys.readouterr().err
    assert main(["config", "show", "--configfile", str(ROOT / "config/test.yaml")]) == 0
    rows = _rows(capsys.readouterr().out)
    assert rows["datasets.train.shards"] == ("2", str(ROOT / "config/test.yaml"))
