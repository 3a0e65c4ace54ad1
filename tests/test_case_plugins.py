"""Case studies as plugins (swarmkit.cases; docs/design.md, "How to add a case study"): discovery through the
entry points, ``--case-module``, ``SWARMKIT_CASE_MODULES`` and ``case_modules``; every bad input's error;
``swarmkit check-case``; an outside case simulated by the CLI, by the pymunk engine's worker processes and by
the workflow.

Discovery that depends on a fresh interpreter (entry points, the environment variable, worker processes)
runs in a subprocess; the error tests run in this process and restore the registry afterwards.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from conftest import scaled

from swarmkit.errors import SwarmkitError

ROOT = Path(__file__).resolve().parents[1]
CASE_D = ROOT / "tests" / "cases" / "case_d.py"
BUILTINS = ["A", "B1", "B2", "C"]


def _python(code: str, *, env: dict[str, str] | None = None, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    environ = {k: v for k, v in os.environ.items() if k != "SWARMKIT_CASE_MODULES"}
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=scaled(300),
        cwd=cwd,
        env={**environ, **(env or {})},
    )


def _swarmkit(*argv: str, env: dict[str, str] | None = None, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    return _python(
        f"import sys\nfrom swarmkit.cli import main\nsys.exit(main({list(argv)!r}))", env=env, cwd=cwd
    )


def _module(folder: Path, name: str, body: str) -> Path:
    path = folder / f"{name}.py"
    path.write_text(textwrap.dedent(body))
    return path


def _case_source(name: str, variable: str = "CASE") -> str:
    """A case module's text: case ``name``, case D's declarations under another name."""
    return textwrap.dedent(f"""
    import dataclasses, importlib.util
    spec = importlib.util.spec_from_file_location("_d_for_{name}", {str(CASE_D)!r})
    d = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(d)
    {variable} = dataclasses.replace(d.CASE, name={name!r})
    """)


# ------------------------------------------------------------------------------------------ discovery
def test_builtins_come_through_the_entry_points_lazily() -> None:
    res = _python(
        """
        import json, sys
        import swarmkit.cases as cases
        before = [m for m in sys.modules if m.startswith("swarmkit.cases.") and m != "swarmkit.cases.base"]
        names = cases.available_cases()
        print(json.dumps([before, names, cases.case_origin("B2"), cases.is_builtin("C")]))
        """
    )
    assert res.returncode == 0, res.stderr
    before, names, origin, builtin = json.loads(res.stdout)
    assert before == []  # importing swarmkit.cases loads no case module
    assert names == BUILTINS and builtin is True
    assert origin == "case module 'swarmkit.cases.b2' (entry point 'B2' of swarmkit)"


def test_builtins_are_found_without_entry_points(registry, monkeypatch) -> None:
    """A checkout whose installed metadata predates the entry points still has the four built-in cases."""
    import importlib.metadata

    monkeypatch.setattr(importlib.metadata, "entry_points", lambda **kw: [])
    for live in (registry._registry, registry._origin, registry._source_of, registry._loaded):
        live.clear()
    registry._state["ready"] = False
    assert registry.available_cases() == BUILTINS
    assert registry.case_origin("A") == "case module 'swarmkit.cases.a'"


def test_an_installed_package_registers_cases_by_entry_point(tmp_path: Path) -> None:
    """A distribution's ``swarmkit.cases`` entry points: a module (its CASE) and a CaseStudy object."""
    _module(tmp_path, "mylab_cases", _case_source("E") + "\nOTHER = dataclasses.replace(CASE, name='F')\n")
    info = tmp_path / "mylab-1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: mylab\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text("[swarmkit.cases]\nE = mylab_cases\nF = mylab_cases:OTHER\n")
    res = _python(
        """
        import json
        from swarmkit.cases import available_cases, case_origin, get_case, is_builtin
        print(json.dumps([available_cases(), case_origin("F"), get_case("E").title, is_builtin("E")]))
        """,
        env={"PYTHONPATH": str(tmp_path)},
    )
    assert res.returncode == 0, res.stderr
    names, origin, title, builtin = json.loads(res.stdout)
    assert names == [*BUILTINS, "E", "F"] and builtin is False
    assert origin == "case module 'mylab_cases:OTHER' (entry point 'F' of mylab)"
    assert title.startswith("Aggregation, quick decisions")


def test_the_environment_variable_adds_modules_by_path_and_by_name(tmp_path: Path) -> None:
    _module(tmp_path, "lab_g", _case_source("G"))
    modules = os.pathsep.join(["tests/cases/case_d.py", "lab_g"])
    res = _python(
        "from swarmkit.cases import CASES\nprint(','.join(CASES), CASES['D'].benchmark_arena)",
        env={"SWARMKIT_CASE_MODULES": modules, "PYTHONPATH": str(tmp_path)},
    )
    assert res.returncode == 0, res.stderr
    assert res.stdout.split() == ["A,B1,B2,C,D,G", "square10"]


def test_load_case_modules_is_idempotent_and_exports_the_modules(registry, monkeypatch, tmp_path) -> None:
    assert registry.load_case_modules([str(CASE_D)]) == ["D"]
    assert registry.load_case_modules([str(CASE_D)]) == ["D"]  # loaded once
    monkeypatch.chdir(ROOT)
    registry.load_case_modules(["tests/cases/case_d.py"])  # the same file by a relative path: no duplicate
    assert os.environ[registry.ENV_VAR] == str(CASE_D)  # absolute: children in other folders find it
    assert list(registry.CASES) == [*BUILTINS, "D"]
    assert registry.get_case("D").params["decision_period"] == 21


# ------------------------------------------------------------------------------------------ errors
def test_unknown_case_names_the_choices_and_how_to_add_one(registry) -> None:
    with pytest.raises(SwarmkitError) as err:
        registry.get_case("E")
    assert str(err.value) == (
        "unknown case 'E'; expected one of A, B1, B2, C (add its module with --case-module or case_modules)"
    )


def test_a_module_that_fails_to_import_is_named_with_its_exception(registry, tmp_path) -> None:
    bad = _module(tmp_path, "broken", "raise RuntimeError('the lab server is down')\n")
    with pytest.raises(SwarmkitError) as err:
        registry.load_case_modules([str(bad)])
    assert str(err.value) == (
        f"case module {str(bad)!r} failed to import: RuntimeError: the lab server is down"
    )
    with pytest.raises(SwarmkitError, match=r"case module 'no_such_lab\.cases' failed to import: "
                       r"ModuleNotFoundError: No module named 'no_such_lab'"):  # fmt: skip
        registry.load_case_modules(["no_such_lab.cases"])
    missing = tmp_path / "missing.py"
    with pytest.raises(SwarmkitError, match="failed to import: FileNotFoundError: no such file"):
        registry.load_case_modules([str(missing)])
    assert registry.available_cases() == BUILTINS  # nothing registered


def test_a_module_without_a_case_is_named(registry, tmp_path) -> None:
    empty = _module(tmp_path, "empty", "X = 1\n")
    with pytest.raises(SwarmkitError) as err:
        registry.load_case_modules([str(empty)])
    assert str(err.value) == (
        f"case module {str(empty)!r} defines no case study: expected a module-level CASE (a CaseStudy) or "
        "CASES (an iterable of CaseStudy)"
    )
    wrong = _module(tmp_path, "wrong", "CASE = 'D'\n")
    with pytest.raises(SwarmkitError, match=r"wrong\.py': CASE/CASES hold str, not CaseStudy"):
        registry.load_case_modules([str(wrong)])


def test_two_modules_defining_one_case_are_both_named(registry, tmp_path) -> None:
    first = _module(tmp_path, "first", _case_source("Z"))
    second = _module(tmp_path, "second", _case_source("Z"))
    registry.load_case_modules([str(first)])
    with pytest.raises(SwarmkitError) as err:
        registry.load_case_modules([str(second)])
    assert str(err.value) == (
        f"case 'Z' is defined twice: by case module {str(first)!r} and by case module {str(second)!r}"
    )
    again = _module(tmp_path, "again", _case_source("A"))  # a built-in's name
    with pytest.raises(
        SwarmkitError, match=r"case 'A' is defined twice: by case module 'swarmkit\.cases\.a'"
    ):
        registry.load_case_modules([str(again)])
    both = _module(
        tmp_path, "both", _case_source("Y") + "\nCASES = [CASE, dataclasses.replace(CASE, title='t')]\n"
    )
    with pytest.raises(SwarmkitError, match="case 'Y' is defined twice"):
        registry.load_case_modules([str(both)])
    assert "Y" not in registry.available_cases()  # all or nothing


def test_a_bad_module_is_one_error_line_and_no_output(registry, monkeypatch, tmp_path, capsys) -> None:
    from swarmkit.cli import main

    bad = _module(tmp_path, "broken", "import no_such_dependency\n")
    monkeypatch.chdir(tmp_path)
    rc = main(["--case-module", str(bad), "simulate", "D", "--runs", "2", "--out", "out", "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 2 and len(err.strip().splitlines()) == 1, err
    assert f"case module {str(bad)!r} failed to import: ModuleNotFoundError" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["broken.py"]


# ------------------------------------------------------------------------------------------ CLI
def test_the_cli_finds_an_outside_case_and_simulates_it(registry, tmp_path) -> None:
    from swarmkit.cli import main
    from swarmkit.data import read_dataset

    out = tmp_path / "d"
    argv = ["--case-module", str(CASE_D), "simulate", "D", "--runs", "3", "--duration", "2", "--seed", "3"]
    assert main([*argv, "--no-progress", "--out", str(out)]) == 0
    ds = read_dataset(out)
    assert ds.case == "D" and len(ds.runs) == 3
    assert ds.config["params"]["decision_period"] == 21.0 and ds.config["robots"] == [1, 8]
    assert os.environ["SWARMKIT_CASE_MODULES"] == str(CASE_D)  # exported for child processes


def test_the_case_module_option_is_not_the_command() -> None:
    from swarmkit.cli import _chosen

    assert _chosen(["--case-module", "simulate", "check-case", "D"]) == "check-case"
    assert _chosen(["--case-module=x.py", "simulate", "D"]) == "simulate"


def test_check_case_passes_for_a_builtin_case() -> None:
    res = _swarmkit("check-case", "A", "--quick")  # the default, at A's scale: some 20 s (docs/own-task.md)
    assert res.returncode == 0, res.stdout + res.stderr
    lines = res.stdout.splitlines()
    assert lines[0] == "PASS import: case A from case module 'swarmkit.cases.a' (entry point 'A' of swarmkit)"
    for check in ("labels", "policy kind", "shapes", "parameters", "engine numba", "engine pymunk"):
        assert any(line.startswith(f"PASS {check}: ") for line in lines), (check, lines)
    assert "the same seeds give the same arrays" in res.stdout
    assert lines[-1] == "check-case A: all 10 checks passed"


def test_check_case_passes_for_an_outside_case_given_by_path() -> None:
    res = _swarmkit("--case-module", "tests/cases/case_d.py", "check-case", "D", "--engine", "pymunk")
    assert res.returncode == 0, res.stdout + res.stderr
    assert "PASS benchmark arena: 'square10'" in res.stdout
    assert "PASS engine pymunk: 2 runs x 5 robots x 1 s: states in -1..7" in res.stdout
    assert "engine numba" not in res.stdout and "numba:" not in res.stdout
    # then D at its own scale (8 robots, 20 s, square10) under pymunk: four scenarios within the budget
    for scenario in ("benchmark", "start regions", "densities", "swarm sizes"):
        assert f"PASS pymunk: {scenario}: " in res.stdout
    assert (
        "PASS pymunk: start regions: 5 runs x 8 robots x 20 s, each quarter and the centre of square10"
        in res.stdout
    )
    assert res.stdout.splitlines()[-1] == "check-case D: all 13 checks passed"


def test_check_case_names_a_module_that_fails_to_import(tmp_path) -> None:
    bad = _module(tmp_path, "broken", "1 / 0\n")
    res = _swarmkit("--case-module", str(bad), "check-case", "D")
    assert res.returncode == 1
    assert res.stdout.splitlines() == [
        f"FAIL import: case module {str(bad)!r} failed to import: ZeroDivisionError: division by zero",
        "check-case D: failed (the case could not be loaded)",
    ]
    res = _swarmkit("check-case", "E")
    assert res.returncode == 1 and res.stdout.startswith("FAIL import: unknown case 'E'; expected one of A")


def test_check_case_fails_bad_declarations_with_the_reason() -> None:
    import dataclasses

    from swarmkit.cases import get_case
    from swarmkit.evaluate.check_case import check_case

    a = get_case("A")
    bad = dataclasses.replace(a, name="A/2", state_labels=a.state_labels[:-1] + ("1 neighbour",), duration=0)
    checks = {c.name: c for c in check_case(bad)}
    assert checks["name"].status == "FAIL" and "'A/2' must match" in checks["name"].detail
    assert checks["labels"].line() == "FAIL labels: state_labels[7] = '1 neighbour' repeats state_labels[1]"
    assert checks["numbers"].line() == "FAIL numbers: duration=0 must be > 0 s"
    assert checks["simulation"].line() == "SKIP simulation: not run: a declaration check failed"
    # a parameter the controller needs and the case does not give fails when the case is made (so when its
    # module is imported), before check-case or any engine runs
    with pytest.raises(SwarmkitError, match="case A: controller parameter 'speed' is missing"):
        dataclasses.replace(a, params={k: v for k, v in a.params.items() if k != "speed"})


def test_check_case_of_a_data_only_case_checks_declarations_only() -> None:
    from swarmkit.cases.base import CaseStudy
    from swarmkit.evaluate.check_case import check_case

    case = CaseStudy(
        name="Lab",
        title="real robots' logs",
        controller=None,
        state_labels=("alone", "in a group"),
        action_labels=("go left", "go right"),
        policy_kind="categorical",
        policy_meaning="P(action | state)",
        fitness=None,
        model1_hidden=4,
        model1_lr=1e-3,
    )
    checks = check_case(case)
    assert [c.status for c in checks[:-1]] == ["PASS"] * (len(checks) - 1)
    assert checks[-1].line() == (
        "SKIP simulation: data-only case (no controller): the declarations are checked, nothing is simulated"
    )


def test_pymunk_worker_processes_find_an_outside_case() -> None:
    """The pymunk engine's worker processes look the case up by name: the exported modules find it there."""
    res = _python(
        f"""
        import numpy as np
        from swarmkit.cases import get_case, load_case_modules
        from swarmkit.sim import rigid
        from swarmkit.sim.arenas import square
        from swarmkit.sim.engine import RunSpec

        load_case_modules([{str(CASE_D)!r}])
        case = get_case("D")
        policy = np.full(case.policy_shape, 0.5)
        runs = [RunSpec(4, policy, square(10.0), np.random.SeedSequence(i)) for i in range(2)]
        rigid._pool(2)  # an existing pool: the runs go to the workers whatever their size
        result = rigid.simulate(case, runs, 1.0, processes=2)
        local = rigid.simulate(case, runs, 1.0, processes=1)
        assert result.case == "D" and np.array_equal(result.log_x, local.log_x, equal_nan=True)
        print("ok")
        """
    )
    assert res.returncode == 0, res.stderr[-3000:]
    assert res.stdout.strip() == "ok"


# ------------------------------------------------------------------------------------------ tools
def test_the_report_judges_only_the_paper_cases(tmp_path: Path) -> None:
    from swarmkit.steps.reproduction import write_report

    (tmp_path / "results").mkdir()
    rows = write_report(
        tmp_path / "results", tmp_path / "r.md", cases=["A", "D"], header={"command": "snakemake -j1 x"}
    )
    text = (tmp_path / "r.md").read_text()
    assert {r.case for r in rows} == {"A"}
    assert "- command: snakemake -j1 x" in text
    assert "## Case D\n\nNot a case study of the paper: its results, with no claim to check." in text
    assert "Not case studies of the paper, so with results and no verdicts: D." in text


def test_reference_policies_fit_any_case() -> None:
    import dataclasses

    import numpy as np

    from swarmkit.cases import get_case
    from swarmkit.evaluate.sim2sim import reference_policies

    assert list(reference_policies(get_case("B1"))) == ["uniform", "straight", "hard-turns"]
    two = dataclasses.replace(  # B1's states, two actions: no pfsm controller takes it, so data-only
        get_case("B1"), name="B3", action_labels=("left", "right"), controller=None, fitness=None
    )
    policies = reference_policies(two)
    assert list(policies) == ["uniform", "only-left", "only-right"]
    assert all(p.shape == (16, 2) and np.allclose(p.sum(axis=1), 1) for p in policies.values())
