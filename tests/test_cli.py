"""The CLI dispatcher: every step registered, usage errors and user errors as one line with exit status 2."""

from __future__ import annotations

import pytest

from swarmkit.cli import build_parser, main

STEPS = {
    "simulate", "combine", "policy", "animate", "train-model1", "evaluate-model1", "desired-states", "model2",
    "optimize", "verify", "benchmark", "evolve", "figure", "summary", "reproduction", "inspect",
    "compare-engines", "sim2sim", "online", "train-model1-members", "config-schema", "estimate",
    "progress", "import", "check-case", "config", "cache", "suite-desired", "suite-report",
    "check-blind-spots",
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


def test_a_step_command_is_built_from_its_classes() -> None:
    """A step's command (swarmkit.cli_steps): one option per Inputs/Outputs field (its flag and help), the
    Settings' options, and run called with the three objects built from the parsed arguments."""
    import argparse
    import dataclasses

    from swarmkit.cli_steps import StepCommand, arg
    from swarmkit.steps import model2

    parser = argparse.ArgumentParser()
    model2.CLI.add_arguments(parser)
    args = parser.parse_args(["--dataset", "d", "--out", "m.json", "--seed", "3"])
    seen = {}

    def fake(settings, inputs, outputs):
        seen.update(settings=settings, inputs=inputs, outputs=outputs)

    assert dataclasses.replace(model2.CLI, step=fake, report=None).run(args) == 0
    assert seen["settings"] == model2.Settings(seed=3)
    assert seen["inputs"] == model2.Inputs(dataset="d")
    assert seen["outputs"] == model2.Outputs(model="m.json")  # --convergence-out not given: the default

    @dataclasses.dataclass(frozen=True)
    class Undeclared:
        path: str = arg("a path", flag="--path")
        other: str = "x"  # not declared with arg(): the command could not fill it

    with pytest.raises(TypeError, match="other"):
        StepCommand(fake, inputs=Undeclared).add_arguments(argparse.ArgumentParser())
