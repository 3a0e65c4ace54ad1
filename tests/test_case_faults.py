"""Faults of a user's case study, each one clear error naming what is wrong, and no partial output
(docs/own-task.md): a controller function of the wrong signature or not compiled, a state outside the case's
at run time, a fitness that returns NaN. (A case module that fails to import: tests/test_case_plugins.py; an
import table with a missing or mistyped column, a data-only case asked to simulate: tests/test_import.py.)
"""

from __future__ import annotations

from pathlib import Path

import numba as nb
import numpy as np
import pytest
from conftest import case_registry_restored

from swarmkit.cases import get_case, load_case_modules
from swarmkit.errors import SwarmkitError
from swarmkit.evaluate.check_case import FAIL, PASS, check_case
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
