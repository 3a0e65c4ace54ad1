"""The pymunk engine (swarmkit.sim.rigid): rigid discs never overlap, runs are deterministic and
independent of the number of processes, and the controllers decide exactly as in the numba engine."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pyarrow.parquet as pq
import pytest
from conftest import scaled
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from swarmkit.cases import get_case
from swarmkit.controllers import forage as FO
from swarmkit.seeding import rng, run_seed, run_streams
from swarmkit.sim import ENGINES, check_engine, rigid
from swarmkit.sim import kernels as K
from swarmkit.sim import simulate as sim_simulate
from swarmkit.sim.arenas import random_rooms, square
from swarmkit.sim.engine import Batch, RunSpec

SQ20 = square(20.0, "square20")
SQ10 = square(10.0, "square10")
CASES = ["A", "B1", "B2", "C"]


def _spec(case_name: str, n: int, arena=SQ20, seed: int = 3, index: int = 0, policy=None) -> RunSpec:
    case = get_case(case_name)
    seq = run_seed(seed, case_name, "rigid", index)
    if policy is None:
        policy = case.random_policy(rng(run_streams(seq)["policy"]))
    return RunSpec(n_robots=n, policy=np.asarray(policy, float), arena=arena, seed=seq)


def _stress_policy(case_name: str) -> np.ndarray:
    """Policies that bring robots together and to the walls: always move / explore, or hard turns."""
    case = get_case(case_name)
    if case.policy_kind == "bernoulli":
        return np.ones(case.policy_shape)
    policy = np.zeros(case.policy_shape)
    policy[:, [0, 7]] = 0.5
    return policy


# --- no overlaps ----------------------------------------------------------------------------------------
@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    seed=st.integers(0, 2**31 - 1),
    case_name=st.sampled_from(CASES),
    n=st.integers(2, 30),
    stress=st.booleans(),
)
def test_no_overlap_in_random_arenas(seed: int, case_name: str, n: int, stress: bool) -> None:
    arena = random_rooms(np.random.default_rng(seed))
    policy = _stress_policy(case_name) if stress else None
    run = rigid.RigidRun(get_case(case_name), _spec(case_name, n, arena, seed, policy=policy), 20.0)
    assert run.overlaps() == (0.0, 0.0)  # spawns are redrawn until every disc is clear
    worst = (0.0, 0.0)
    while not run.done:
        run.advance(1)
        rr, rw = run.overlaps()
        worst = (max(worst[0], rr), max(worst[1], rw))
    assert worst[0] <= rigid.OVERLAP_TOL and worst[1] <= rigid.OVERLAP_TOL, worst
    # every robot is still inside the arena
    assert arena.contains_many(run.positions()[:, 0], run.positions()[:, 1]).all()


def test_discs_driven_into_a_wall_and_each_other_do_not_overlap() -> None:
    """Bypass the controllers: command 1.4 m/s straight into a wall and into a crowd for 10 s."""
    case = get_case("A")
    run = rigid.RigidRun(case, _spec("A", 12, SQ10, policy=np.zeros((8, 1))), 10.0)
    xs = np.linspace(-3.0, 3.0, 12)
    run.place(xs, np.full(12, 5.0))
    worst = (0.0, 0.0)
    for k in range(200):
        run._U[0] = -0.5 * np.sign(run._F[K.F_X, :12]) if k > 100 else 0.0
        run._U[1] = 1.0  # towards the wall y = 10
        run._U[2] = 0.0
        run._move()
        worst = tuple(max(a, b) for a, b in zip(worst, run.overlaps(), strict=True))
    y = run._F[K.F_Y, :12]
    assert np.all(y > 10.0 - rigid.ROBOT_RADIUS - rigid.OVERLAP_TOL)
    assert np.all(y < 10.0 - rigid.ROBOT_RADIUS + rigid.CONTACT_TOL)  # pressed against the wall
    assert worst[0] <= rigid.OVERLAP_TOL and worst[1] <= rigid.OVERLAP_TOL, worst
    assert np.all(run._I[K.I_MOVING, :12] == 0)  # a wall contact clears the moving flag
    assert run.wall_contacts > 0


def test_spawn_overlaps_are_redrawn_and_other_draws_kept() -> None:
    spec = _spec("B1", 30, SQ10, seed=11)
    b = Batch(get_case("B1"), [spec], 1.0)
    run = rigid.RigidRun(get_case("B1"), spec, 1.0)
    same = (b.arrays.F[0, K.F_X, :30] == run._F[K.F_X, :30]) & (
        b.arrays.F[0, K.F_Y, :30] == run._F[K.F_Y, :30]
    )
    assert 0 < (~same).sum() <= run.spawn_redrawn  # this seed has overlapping spawns
    np.testing.assert_array_equal(b.arrays.F[0, K.F_PSI, :30], run._F[K.F_PSI, :30])
    np.testing.assert_array_equal(b.arrays.I[0], run._I)
    np.testing.assert_array_equal(b.arrays.rng[0], run.arrays.rng[0])
    assert run.overlaps() == (0.0, 0.0)


# --- determinism ----------------------------------------------------------------------------------------
@pytest.mark.parametrize("case_name", CASES)
def test_same_seed_same_run(case_name: str) -> None:
    case = get_case(case_name)
    spec = _spec(case_name, 15)
    a = rigid.RigidRun(case, spec, 20.0)
    a.advance()
    b = rigid.RigidRun(case, spec, 20.0)
    for chunk in (7, 93, 1000):  # chunking does not matter
        b.advance(chunk)
    ra, rb = a.result(), b.result()
    for key in ra:
        np.testing.assert_array_equal(ra[key], rb[key], err_msg=key)
    other = rigid.RigidRun(case, _spec(case_name, 15, index=1), 20.0)
    other.advance()
    assert not np.array_equal(other.result()["log_x"], ra["log_x"])


def test_results_independent_of_processes(monkeypatch) -> None:
    monkeypatch.setattr(rigid, "IN_PROCESS_WORK", 0)  # use the pool even for this small batch
    case = get_case("B2")
    specs = [_spec("B2", n, index=i) for i, n in enumerate([3, 9, 5])]
    one = rigid.simulate(case, specs, 5.0, processes=1)
    two = sim_simulate(case, specs, 5.0, engine="pymunk", processes=2)
    for field in (
        "n_robots",
        "fitness",
        "log_fitness",
        "log_x",
        "log_y",
        "log_heading",
        "log_state",
        "counts",
        "n_decisions",
        "n_clamped",
        "log_time",
    ):
        np.testing.assert_array_equal(getattr(one, field), getattr(two, field), err_msg=field)
    # a run's result does not depend on the batch it is in
    alone = rigid.simulate(case, specs[1:2], 5.0, processes=1)
    np.testing.assert_array_equal(alone.log_x[0, :, :9], one.log_x[1, :, :9])
    assert one.log_x.shape == (3, 10, 9) and np.isnan(one.log_x[0, :, 3:]).all()


def test_engine_choice() -> None:
    assert ENGINES == ("numba", "pymunk")
    with pytest.raises(Exception, match="engine 'box2d'"):
        check_engine("box2d")


# --- the same decisions as the numba engine ----------------------------------------------------------------
def _twin(case_name: str, n: int, policy: np.ndarray, **params: float):
    case = get_case(case_name)
    if params:
        case = case.with_params(**params)
    spec = _spec(case_name, n, policy=policy)
    return case, Batch(case, [spec], 10.0), rigid.RigidRun(case, spec, 10.0)


def _set_scene(b: Batch, run: rigid.RigidRun, x, y, psi, **int_fields) -> None:
    n = len(x)
    b.arrays.F[0, K.F_X, :n] = x
    b.arrays.F[0, K.F_Y, :n] = y
    b.arrays.F[0, K.F_VX, :n] = 0.0
    b.arrays.F[0, K.F_VY, :n] = 0.0
    b.arrays.F[0, K.F_PSI, :n] = psi
    for name, values in int_fields.items():
        _row(b, name)[:n] = values
        _row(run, name)[:n] = values  # the rigid run's own arrays (run._I views them)
    run.place(x, y, psi)


def _row(b: Batch | rigid.RigidRun, name: str) -> np.ndarray:
    """Run 0's int row ``name``, writable: the engine's (``I_ST``: kernels) or a named field (``timer``, the
    behaviour's own: :meth:`Batch.field`, :meth:`RigidRun.field`)."""
    return b.arrays.I[0, getattr(K, name)] if name.isupper() else b.field(name)[0]


def _assert_same_decisions(b: Batch, run: rigid.RigidRun, steps: int = 1) -> None:
    b.advance(steps)
    run.advance(steps)
    n = run.n
    mine, theirs = b.arrays, run.arrays
    np.testing.assert_array_equal(mine.I[0, :, :n], theirs.I[0, :, :n])  # every controller field
    controller_rows = slice(K.F_FREE, None)
    np.testing.assert_array_equal(mine.F[0, controller_rows, :n], theirs.F[0, controller_rows, :n])
    np.testing.assert_array_equal(mine.F[0, K.F_PSI, :n], theirs.F[0, K.F_PSI, :n])
    np.testing.assert_array_equal(mine.counts[0], theirs.counts[0])
    np.testing.assert_array_equal(mine.stats[0], theirs.stats[0])
    np.testing.assert_array_equal(mine.rng[0], theirs.rng[0])  # the same random draws were made
    np.testing.assert_array_equal(mine.RS[0], theirs.RS[0])
    np.testing.assert_array_equal(mine.items[0], theirs.items[0])


def test_scene_a_decides_as_numba() -> None:
    # a cluster of 4 (states 3), a pair (1), a loner (0) next to a wall (the bounce probe fires)
    policy = np.linspace(0.1, 0.9, 8)[:, None]
    _, b, run = _twin("A", 7, policy)
    x = np.array([0.0, 1.0, 0.0, 1.0, 8.0, 9.0, 18.9])
    y = np.array([0.0, 0.0, 1.0, 1.0, 8.0, 8.0, 0.0])
    _set_scene(b, run, x, y, np.zeros(7), timer=[1, 5, 1, 7, 1, 1, 1], I_ST=[-1, 3, 2, 3, -1, 1, 0])
    _assert_same_decisions(b, run)
    assert b.arrays.stats[0, K.S_NDEC] > 0


def test_scene_b1_decides_as_numba() -> None:
    policy = np.full((16, 8), 1.0 / 8)
    _, b, run = _twin("B1", 5, policy)
    # robot 0 sees 1 in front, 2 on its left (+90), 3 behind; robot 4 alone, facing a wall 1 m ahead
    x = np.array([0.0, 1.0, 0.0, -1.0, 18.5])
    y = np.array([0.0, 0.2, 1.0, 0.0, 5.0])
    psi = np.array([0.0, 1.0, -2.0, 0.5, 0.0])
    _set_scene(b, run, x, y, psi, timer=[1, 1, 3, 1, 1], I_ST=[-1, 4, 0, 0, -1])
    _assert_same_decisions(b, run)
    assert run._I[K.I_ST, 0] == 8 | 4 | 2


def test_scene_c_decides_as_numba() -> None:
    policy = np.linspace(0.0, 1.0, 30)[:, None]
    case, b, run = _twin("C", 4, policy)
    # robot 0 in the nest choosing, 1 heading home with food, 2 exploring far out, 3 resting in the nest
    x = np.array([0.5, 6.0, 12.0, -1.0])
    y = np.array([0.5, 0.0, 12.0, 0.0])
    psi = np.array([0.0, math.pi, 0.3, 0.0])
    _set_scene(
        b,
        run,
        x,
        y,
        psi,
        chose=[0, 1, 1, 1],
        explore=[1, 1, 1, 0],
        holds=[0, 1, 0, 0],
        timer=[4, 2, 1, 1],
    )
    nest = FO.FORAGE.run_fields.index("nest")  # run fields are RS slots, in declared order
    b.arrays.RS[0, nest] = run._RS[nest] = 9.5
    _assert_same_decisions(b, run)
    assert run._I[K.I_ST, 0] >= 0  # robot 0 decided


# --- the dataset path ------------------------------------------------------------------------------------
def test_simulate_command_with_pymunk(tmp_path) -> None:
    out = tmp_path / "vs4"
    cmd = [
        sys.executable,
        "-m",
        "swarmkit",
        "simulate",
        "A",
        "--engine",
        "pymunk",
        "--runs",
        "2",
        "--duration",
        "5",
        "--dataset",
        "vs4",
        "--threads",
        "1",
        "--no-progress",
        "--out",
        str(out),
    ]
    subprocess.run(cmd, check=True, capture_output=True, timeout=scaled(600))
    from swarmkit.data import read_dataset

    ds = read_dataset(out)
    assert len(ds.runs) == 2 and set(ds.log["time"].round(3)) == {0.5 * k for k in range(1, 11)}
    config = json.loads(pq.read_schema(out / "runs.parquet").metadata[b"swarmkit.config"])
    assert config["engine"] == "pymunk"
    numba_out = tmp_path / "numba"
    subprocess.run(
        cmd[:5] + ["--engine", "numba"] + cmd[7:-1] + [str(numba_out)], check=True, timeout=scaled(600)
    )
    config = json.loads(pq.read_schema(numba_out / "runs.parquet").metadata[b"swarmkit.config"])
    assert "engine" not in config  # numba datasets are the files they were before the choice existed


def test_bad_run_fails_before_any_worker_starts(monkeypatch) -> None:
    from swarmkit.errors import SwarmkitError

    case = get_case("A")
    good = _spec("A", 3)
    bad = RunSpec(n_robots=3, policy=np.ones((8, 2)), arena=SQ20, seed=good.seed)
    rigid._POOL.pop(7, None)
    for work in (rigid.IN_PROCESS_WORK, 0):  # the in-process path and the pool's path
        monkeypatch.setattr(rigid, "IN_PROCESS_WORK", work)
        with pytest.raises(SwarmkitError, match=r"run 1: policy has shape \(8, 2\)"):
            rigid.simulate(case, [good, bad], 5.0, processes=7)
    assert 7 not in rigid._POOL
