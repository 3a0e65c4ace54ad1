"""The behaviour API (swarmkit.sim.behaviour, compiled by swarmkit.sim.codegen): every bad input gets one
clear error that names the function (file:line) and what was expected, before anything runs or is written."""

from __future__ import annotations

import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import case_registry_restored, scaled

from swarmkit.cases.base import CaseStudy
from swarmkit.errors import SwarmkitError
from swarmkit.sim.behaviour import Behaviour, Fitness, forward, stand_still, velocity

HERE = Path(__file__).resolve()
FAULTS = HERE.parent / "cases" / "case_behaviour_faults.py"


def _line_of(fn, text: str) -> int:
    """The file line of the first source line of ``fn`` containing ``text``."""
    import inspect

    lines, start = inspect.getsourcelines(fn)
    return start + next(k for k, line in enumerate(lines) if text in line)


def _case(behaviour: Behaviour, **kw) -> CaseStudy:
    return CaseStudy(
        name="T",
        title="t",
        controller=behaviour,
        state_labels=("a", "b"),
        action_labels=kw.pop("actions", ("move",)),
        policy_kind=kw.pop("kind", "bernoulli"),
        policy_meaning="-",
        fitness=Fitness(name="n", label="n", function=_size),
        params={},
        model1_hidden=2,
        model1_lr=1e-3,
    )


def _size(swarm, run, params):
    return float(swarm.n)


def _state(me, run, params):
    return 0


def _act(me, action, run, params):
    return velocity(0.1, 0.0)


def _reads_undeclared(me, run, params):
    return me.directon  # a typo of a field the behaviour does not declare


def _writes_engine(me, action, run, params):
    me.x = 3.0
    return stand_still()


def _wrong_agent(me, action, run, params):
    return forward(0.5, 0.1)


def _unknown_param(me, action, run, params):
    return velocity(params.sped, 0.0)


def _no_motion(me, action, run, params):
    me.direction = 1.0


def _wrong_names(me, a, run, params):
    return stand_still()


def test_a_field_read_but_not_declared_names_file_line_and_the_fields() -> None:
    b = Behaviour(
        name="t",
        agent="particle",
        params={"decision_period": 5},
        local_state=_reads_undeclared,
        act=_act,
        fields={"direction": float},
    )
    with pytest.raises(SwarmkitError) as err:
        _case(b)
    msg = str(err.value)
    assert f"{HERE}:{_line_of(_reads_undeclared, 'me.directon')}:" in msg
    assert "me.directon is not a field of the robot (did you mean 'direction'?)" in msg
    assert "fields={'directon': float}" in msg and "\n" not in msg


def test_a_part_with_the_wrong_parameter_names_is_refused_by_name() -> None:
    with pytest.raises(SwarmkitError) as err:
        Behaviour(
            name="t", agent="particle", params={"decision_period": 5}, local_state=_state, act=_wrong_names
        )
    msg = str(err.value)
    assert f"_wrong_names ({HERE}:{_line_of(_wrong_names, 'def ')})" in msg
    assert "takes (me, a, run, params); expected (me, action, run, params)" in msg


def test_a_compiled_part_is_refused_with_what_to_give_instead() -> None:
    import numba

    with pytest.raises(SwarmkitError, match="is a numba-compiled function; give the plain Python function"):
        Behaviour(
            name="t",
            agent="particle",
            params={},
            local_state=numba.njit(_state),
            act=_act,
            decision_period=None,
        )


def test_a_write_to_an_engine_field_is_refused() -> None:
    b = Behaviour(
        name="t", agent="particle", params={"decision_period": 5}, local_state=_state, act=_writes_engine
    )
    with pytest.raises(SwarmkitError) as err:
        _case(b)
    msg = str(err.value)
    assert f"{HERE}:{_line_of(_writes_engine, 'me.x = 3.0')}:" in msg
    assert "me.x is the engine's and read-only: a behaviour moves the robot by returning a motion" in msg


@pytest.mark.parametrize(
    ("act", "needle", "expected"),
    [
        (
            _wrong_agent,
            "forward(0.5",
            "forward() is the other agent's motion; a particle agent moves with velocity()",
        ),
        (
            _unknown_param,
            "params.sped",
            "params.sped is not a parameter of the behaviour (did you mean 'speed'?)",
        ),
    ],
)
def test_parts_are_checked_against_the_behaviour(act, needle, expected) -> None:
    b = Behaviour(
        name="t", agent="particle", params={"decision_period": 5, "speed": 0.3}, local_state=_state, act=act
    )
    with pytest.raises(SwarmkitError) as err:
        _case(b)
    assert f"{HERE}:{_line_of(act, needle)}:" in str(err.value) and expected in str(err.value)


def test_an_act_that_returns_no_motion_is_refused() -> None:
    b = Behaviour(
        name="t",
        agent="particle",
        params={"decision_period": 5},
        local_state=_state,
        act=_no_motion,
        fields={"direction": float},
    )
    with pytest.raises(SwarmkitError, match=r"act \(_no_motion\) returns no motion; return velocity"):
        _case(b)


def test_engine_options_are_checked_when_declared() -> None:
    with pytest.raises(SwarmkitError, match="walls='turn' is for oriented agents, not particle"):
        Behaviour(
            name="t",
            agent="particle",
            params={"decision_period": 5},
            local_state=_state,
            act=_act,
            walls="turn",
        )
    with pytest.raises(SwarmkitError, match="decision_period='period' is not one of its params"):
        Behaviour(
            name="t", agent="particle", params={}, local_state=_state, act=_act, decision_period="period"
        )
    with pytest.raises(SwarmkitError, match="needs local_state and act"):
        Behaviour(name="t", agent="particle", params={}, act=_act, decision_period=None)


def test_a_nan_motion_stops_the_run_naming_the_part_and_writes_nothing(tmp_path: Path) -> None:
    """The real path: ``swarmkit simulate`` of a case whose act returns NaN; one line, status 2, no file."""
    out = tmp_path / "data"
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "swarmkit",
            "--case-module",
            str(FAULTS),
            "simulate",
            "Nanny",
            "--out",
            str(out),
            "--runs",
            "2",
            "--dataset",
            "t",
            "--no-progress",
        ],
        capture_output=True,
        text=True,
        timeout=scaled(600),
    )
    assert proc.returncode == 2, proc.stderr
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, proc.stderr
    act_line = FAULTS.read_text().splitlines().index("def act(me, action, run, params):") + 1
    where = f"{FAULTS}:{act_line}"
    assert re.search(
        r"the behaviour's act \(.*act \(" + re.escape(where) + r"\)\) returned a motion that is not", lines[0]
    ), lines[0]
    assert not out.exists() or not any(out.iterdir())


def test_the_good_case_of_the_same_kernel_runs_and_counts_its_decisions() -> None:
    from swarmkit.cases import get_case, load_case_modules
    from swarmkit.seeding import run_seed
    from swarmkit.sim.arenas import square
    from swarmkit.sim.engine import Batch, RunSpec

    with case_registry_restored():  # no case left behind for the next test
        load_case_modules([str(FAULTS)])
        case = get_case("Nanny").with_params(fault=0.0)
    spec = RunSpec(
        n_robots=3, policy=np.ones((2, 1)), arena=square(20.0, "square20"), seed=run_seed(1, "N", "t", 0)
    )
    b = Batch(case, [spec], 2.0)
    b.advance()
    assert b.n_decisions[0] >= 3  # every robot decides on its first step
    assert np.all(b.field("held0")[0, :3] == 0.3) and math.isfinite(b.fitness()[0])
    assert set(b.field("action")[0, :3]) == {0}  # policy 1: every robot moves


def test_a_case_pickles_by_name_and_parameters_and_refuses_what_it_cannot_rebuild() -> None:
    """The pymunk engine's worker processes get the case itself (no name lookup in the engine)."""
    import dataclasses
    import pickle

    from swarmkit.cases import get_case

    b2 = get_case("B2").with_params(speed=0.4)
    again = pickle.loads(pickle.dumps(b2))
    assert again == b2 and again.params["speed"] == 0.4 and again.controller is b2.controller
    other = dataclasses.replace(get_case("A"), duration=5.0)  # not the registered A up to parameters
    with pytest.raises(SwarmkitError, match="differs from the registered case of that name"):
        pickle.dumps(other)
