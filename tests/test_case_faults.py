"""Faults of a user's case study, each one clear error naming what is wrong, and no partial output
(docs/own-task.md): a controller function of the wrong signature or not compiled, a state outside the case's
at run time, a fitness that returns NaN. (A case module that fails to import: tests/test_case_plugins.py; an
import table with a missing or mistyped column, a data-only case asked to simulate: tests/test_import.py.)
"""

from __future__ import annotations

import re
from pathlib import Path

import numba as nb
import numpy as np
import pytest
from conftest import case_registry_restored

from swarmkit.cases import get_case, load_case_modules
from swarmkit.errors import SwarmkitError
from swarmkit.evaluate.check_case import FAIL, PASS, SKIP, check_case
from swarmkit.seeding import run_seed
from swarmkit.sim.arenas import square
from swarmkit.sim.controller import Controller
from swarmkit.sim.engine import Batch, RunSpec

FAULTY = Path(__file__).resolve().parent / "cases" / "case_faulty.py"


@pytest.fixture(scope="module")
def faulty():
    with case_registry_restored():
        load_case_modules([str(FAULTY)])
        yield get_case("Faulty")


@nb.njit
def _init(n, params, F, I, RS, rng):
    return None


@nb.njit
def _control_missing_ref(n, stepno, X, Y, cs, sn, nn, lx, ly, sensed, cell, F, I, RS, acc, params, policy):
    return None


def _plain_control(*args):
    return None


def test_a_control_function_of_the_wrong_signature_is_named_at_creation():
    with pytest.raises(SwarmkitError) as err:
        Controller(name="mine", agent="particle", params={}, init=_init, control=_control_missing_ref)
    msg = str(err.value)
    assert "controller 'mine'" in msg
    assert "test_case_faults._control_missing_ref" in msg
    assert "17" in msg and "23" in msg  # the arguments it takes and those control must take


def test_a_function_that_is_not_compiled_is_named_at_creation():
    with pytest.raises(
        SwarmkitError,
        match=r"control = .*_plain_control \(.*test_case_faults.py:\d+\) is not a numba-compiled",
    ):
        Controller(name="mine", agent="particle", params={}, init=_init, control=_plain_control)


def _batch(case, fault: float) -> Batch:
    policy = np.full(case.policy_shape, 0.5)
    spec = RunSpec(4, policy, square(10.0, "square10"), run_seed(1, "Faulty", "t", 0))
    return Batch(case.with_params(fault=fault), [spec], 5.0)


def test_a_correct_run_of_the_faulty_module_passes(faulty):
    b = _batch(faulty, 0.0)
    b.advance()
    assert b.fitness().tolist() == [4.0]
    assert b.counts().sum() > 0


def test_a_state_outside_the_case_at_run_time_stops_the_engine_naming_the_control_function(faulty):
    b = _batch(faulty, 1.0)
    with pytest.raises(SwarmkitError) as err:
        b.advance()
    msg = str(err.value)
    assert "case Faulty: the controller's control function" in msg
    assert ".control (" in msg and "case_faulty.py:" in msg and "a state outside 0..3" in msg
    assert b.counts().sum() == 0  # nothing was counted out of bounds


def test_a_nan_fitness_stops_the_engine_naming_the_fitness_function(faulty):
    b = _batch(faulty, 2.0)
    with pytest.raises(
        SwarmkitError,
        match=r"case Faulty: the fitness function \(.*\.fitness \(.*case_faulty\.py:\d+\)\) returned nan",
    ):
        b.advance()


def test_check_case_reports_both_faults_in_both_engines(faulty):
    for fault, words in ((1.0, "a state outside 0..3"), (2.0, "returned nan")):
        checks = {c.name: c for c in check_case(faulty.with_params(fault=fault))}
        for engine in ("engine numba", "engine pymunk"):
            assert checks[engine].status == FAIL, checks[engine].line()
            assert words in checks[engine].detail
    assert all(c.status != FAIL for c in check_case(faulty))
    assert {c.status for c in check_case(faulty) if c.name.startswith("engine")} == {PASS}


def test_simulate_of_a_faulty_case_writes_nothing(tmp_path, capsys, registry):
    from swarmkit.cli import main

    out = tmp_path / "data"
    argv = ["--case-module", str(FAULTY), "simulate", "Faulty", "--out", str(out), "--runs", "3"]
    code = main([*argv, "--param", "fault=1", "--no-progress"])
    err = capsys.readouterr().err
    assert code != 0
    assert "a state outside 0..3" in err
    assert not out.exists() or not list(out.iterdir())  # no table, not even a temporary file
    assert main([*argv, "--no-progress"]) == 0  # the same command without the fault writes the dataset
    assert sorted(p.name for p in out.iterdir()) == ["log.parquet", "runs.parquet", "transitions.parquet"]


# ----------------------------------------------------------------------- rare faults: the default check
@pytest.fixture(scope="module")
def rare(faulty):
    """Cases FaultyRegion (a NaN F_g only while a robot is in the north-east corner of square20) and
    FaultyCrowd (a state out of range only with 4+ neighbours): Faulty's kernel, 20 robots, 5 s."""
    return {name: get_case(name) for name in ("FaultyRegion", "FaultyCrowd")}


RARE_FAULTS = [
    ("FaultyRegion", r"the fitness function \(.*\.fitness \(.*case_faulty\.py:\d+\)\) returned nan"),
    (
        "FaultyCrowd",
        r"the controller's control function \(.*\.control \(.*\) gave \d+ decision\(s\) a state "
        r"outside 0\.\.3",
    ),
]


@pytest.mark.parametrize(("name", "fault"), RARE_FAULTS)
def test_the_default_check_finds_a_rare_fault_that_the_quick_check_misses(rare, name, fault):
    case = rare[name]
    quick = check_case(case, quick=True)
    assert [c.status for c in quick] == [PASS] * len(quick)  # 2 runs of 5 robots for 1 s: never there
    checks = check_case(case)
    failed = [c for c in checks if c.status == FAIL]
    assert failed, [c.line() for c in checks]
    for check in failed:  # each names the fault, and the run and the time it happened in
        assert re.search(f"case {name}: {fault}", check.detail), check.line()
        assert re.match(
            r"run \d+ \(\d+ robots .*, a random policy\), between t = \d+ and \d+ s: ", check.detail
        )


def test_the_region_fault_is_found_where_the_swarm_starts_in_that_corner(rare):
    checks = {c.name: c for c in check_case(rare["FaultyRegion"], engines=["numba"])}
    regions = checks["numba: start regions"]
    assert regions.status == FAIL
    assert regions.detail.startswith("run 0 (20 robots starting in the north-east quarter of square20")
    assert checks["numba: densities"].status == PASS  # square20 scaled to 1/2, 1/4: no robot past 12 m


def test_the_crowd_fault_is_found_at_a_higher_density(rare):
    checks = {c.name: c for c in check_case(rare["FaultyCrowd"], engines=["numba"])}
    assert checks["numba: benchmark"].status == PASS  # 20 robots spread over square20: rarely 4 neighbours
    dense = checks["numba: densities"]
    assert dense.status == FAIL and "(20 robots in square20 scaled to 0.25 of its width" in dense.detail


def test_check_case_command_fails_a_rare_fault_by_default_and_passes_it_with_quick(capsys, registry):
    from swarmkit.cli import main

    argv = ["--case-module", str(FAULTY), "check-case", "FaultyCrowd"]
    assert main([*argv, "--quick"]) == 0
    assert capsys.readouterr().out.splitlines()[-1] == "check-case FaultyCrowd: all 10 checks passed"
    assert main([*argv, "--no-progress", "--engine", "numba"]) == 1
    out = capsys.readouterr().out.splitlines()
    assert "FAIL numba: densities: run 2 (20 robots in square20 scaled to 0.25 of its width" in "\n".join(out)
    assert out[-1] == "check-case FaultyCrowd: 1 of 13 checks failed"


def test_the_budget_stops_the_check_and_says_what_it_did_not_cover(rare, monkeypatch, capsys, registry):
    """A clock that gains 1 s at every look: a 4 s budget runs out in the first scenario's runs, a 3 s one
    before they start."""
    import itertools

    import swarmkit.evaluate.check_at_scale as cc
    from swarmkit.cli import main

    ticks = itertools.count()
    monkeypatch.setattr(cc, "_monotonic", lambda: float(next(ticks)))
    checks = {
        c.name: c
        for c in cc.check_at_scale(rare["FaultyCrowd"].with_params(fault=0.0), budget=4, duration=20)
    }
    first = checks["numba: benchmark"]
    assert first.status == SKIP
    assert re.fullmatch(
        r"stopped by the 4 s budget at t = (5|10|15) of 20 s of every run \(8 runs x 20 robots x 20 s, .*\); "
        "no fault until then",
        first.detail,
    )
    rest = [c for name, c in checks.items() if name != "numba: benchmark"]
    assert len(rest) == 7 and all(
        c.status == SKIP and c.detail.startswith("not run: the 4 s budget") for c in rest
    )
    # the command: exit 0 (nothing failed), and the summary names what was not covered
    code = main(["--case-module", str(FAULTY), "check-case", "Faulty", "--budget", "3", "--no-progress"])
    out = capsys.readouterr().out.splitlines()
    assert code == 0
    assert out[-2].startswith(
        "check-case Faulty: the 3 s budget was spent before 8 scenario(s) ran to the end"
    )
    assert out[-1] == "check-case Faulty: the 10 checks that ran passed; 8 not covered"
