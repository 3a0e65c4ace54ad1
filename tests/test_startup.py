"""Job start-up: a command imports only what its own step uses (swarmkit.commands, docs/performance.md).

Every workflow job is one ``swarmkit`` process; importing torch (2 s on a slow host) for a dataset shard, a
combine or a figure made start-up most of the tiny configuration's run. Each check runs in a fresh
interpreter, so what an earlier test imported does not hide an import here.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from conftest import scaled

from swarmkit.commands import COMMANDS

#: The commands whose step trains or runs Model 1 (the network is torch); every other one must not load it.
LEARNING = {"train-model1", "train-model1-members", "evaluate-model1", "desired-states", "evolve", "online"}


def _modules_after(code: str) -> set[str]:
    out = subprocess.run(
        [sys.executable, "-c", code + "\nimport json, sys\nprint(json.dumps(sorted(sys.modules)))"],
        capture_output=True,
        text=True,
        check=True,
        timeout=scaled(300),
    ).stdout
    return set(json.loads(out.splitlines()[-1]))


def test_help_imports_no_step() -> None:
    """``swarmkit --help`` lists every command from the registration list, importing none of them."""
    loaded = _modules_after(
        "import contextlib, io\nfrom swarmkit.cli import main\n"
        "with contextlib.suppress(SystemExit), contextlib.redirect_stdout(io.StringIO()):\n"
        "    main(['--help'])"
    )
    assert not {m for m in loaded if m.startswith("swarmkit.commands.") or m.startswith("swarmkit.steps")}
    assert not {"numpy", "numba", "pandas", "torch"} & loaded


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_a_commands_help_loads_no_torch_numba_or_pandas(name: str) -> None:
    """One command's parser (its ``--help``) imports its declaration's module (its step's, for a step), no
    heavy library."""
    loaded = _modules_after(f"from swarmkit.cli import build_parser\nbuild_parser([{name!r}])")
    assert COMMANDS[name].module in loaded
    assert not {"torch", "numba", "pandas", "matplotlib"} & loaded


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_a_commands_help_prints(name: str) -> None:
    """Every command's ``--help`` prints (a literal "%" in a help text once crashed argparse's formatting)."""
    from swarmkit.cli import build_parser

    parser = build_parser([name])
    with pytest.raises(SystemExit) as stop:
        parser.parse_args([name, "--help"])
    assert stop.value.code == 0


def test_non_learning_steps_do_not_import_torch() -> None:
    """The CLI and the steps that do not run Model 1, with what they import when they run, leave torch out."""
    modules = [
        "swarmkit.cli",
        "swarmkit.steps.simulate",
        "swarmkit.steps.model2",
        "swarmkit.steps.optimize",
        "swarmkit.steps.verify",
        "swarmkit.steps.benchmark",
        "swarmkit.steps.figures",
        "swarmkit.steps.inspect",
        "swarmkit.steps.policy",
        "swarmkit.data.io",
        "swarmkit.data.dataset",
        "swarmkit.sim.engine",
        "swarmkit.model2.estimator",
        "swarmkit.optimize.optimizer",
        "swarmkit.verify.propositions",
        "swarmkit.evaluate.benchmark",
        "swarmkit.verify.inspection",
        "swarmkit.plots.registry",
        "swarmkit.report.claims",
        "swarmkit.report.render",
    ]
    loaded = _modules_after("\n".join(f"import {m}" for m in modules))
    assert set(modules) <= loaded
    assert "torch" not in loaded


def test_every_command_module_is_registered() -> None:
    """The registration list names every module of swarmkit.commands, and each entry's declaration (a
    module, or a step's StepCommand) has the two functions the CLI calls."""
    import pkgutil

    import swarmkit.commands
    from swarmkit.commands import load

    found = {m.name for m in pkgutil.iter_modules(swarmkit.commands.__path__) if not m.name.startswith("_")}
    modules = {c.module for c in COMMANDS.values()}
    assert {f"swarmkit.commands.{m}" for m in found} <= modules
    assert all(m.startswith(("swarmkit.commands.", "swarmkit.steps.")) for m in modules)
    for command in COMMANDS.values():
        target = load(command.target)
        assert callable(target.add_arguments) and callable(target.run)


def test_help_loads_no_case_module() -> None:
    """``swarmkit --case-module MOD <step> --help`` names the module without loading it (nor numpy)."""
    loaded = _modules_after(
        "import contextlib, io\nfrom swarmkit.cli import main\n"
        "with contextlib.suppress(SystemExit), contextlib.redirect_stdout(io.StringIO()):\n"
        "    main(['--case-module', 'tests/cases/case_d.py', 'check-case', '--help'])"
    )
    assert "swarmkit.commands.check_case" in loaded
    assert not {m for m in loaded if m.startswith("swarmkit.cases") or "case_d" in m}
    assert not {"numpy", "numba", "pandas", "torch"} & loaded
