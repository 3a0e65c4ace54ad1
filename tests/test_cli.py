"""The CLI dispatcher: every step registered, usage errors and user errors as one line with exit status 2."""

from __future__ import annotations

import pytest

from swarmkit.cli import build_parser, main

STEPS = {
    "simulate", "combine", "policy", "animate", "train-model1", "evaluate-model1", "desired-states", "model2",
    "optimize", "verify", "benchmark", "evolve", "figure", "summary", "reproduction", "inspect",
    "compare-engines", "sim2sim", "online", "train-model1-members", "config-schema", "estimate",
    "progress", "import", "check-case",
}  # fmt: skip


def run_cli(argv: list[str]) -> int:
    """Exit status of ``swarmkit argv``, whether it returns (user errors) or exits (usage errors)."""
    try:
        return main(argv)
    except SystemExit as exc:
        return int(exc.code)


def test_every_step_is_registered() -> None:
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    assert set(sub.choices) == STEPS


@pytest.mark.parametrize(
    "argv",
    [
        ["simulate", "A", "--out", "x", "--no-such-option"],  # usage error
        ["simulate"],  # missing arguments
        ["no-such-step"],
        ["simulate", "Z", "--out", "x"],  # user error: unknown case
    ],
)
def test_errors_are_one_line_with_status_2(argv, capsys, tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    assert run_cli(argv) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1, err
    assert "error:" in err
    assert not list(tmp_path.iterdir())
