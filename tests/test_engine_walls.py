"""No robot ever ends outside its arena: every case, square and random arenas, many seeded runs.

The walls are impassable only through the engine's wall rules (the 1 s look-ahead kill, the bounce and turn
probes); there is no collision physics behind them, so this is the property that keeps a run meaningful.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from swarmkit.cases import get_case
from swarmkit.seeding import rng, run_seed, run_streams
from swarmkit.sim import arenas  # our own module: an import error fails every test here, never a skip
from swarmkit.sim.engine import Batch, RunSpec
from swarmkit.sim.geometry import in_free_space

SETTINGS = settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _arena(kind: str, seq: np.random.SeedSequence):
    if kind == "square20":
        return arenas.square(20.0, "square20")
    if kind == "square10":
        return arenas.square(10.0, "square10")
    return arenas.random_rooms(rng(run_streams(seq)["arena"]))


def _inside(arena, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Free space by the even-odd ray test, with a ray of the test's own length (twice the walls' bounding
    diagonal, plus 1 m) rather than the arena's ``reach``: the oracle does not trust the arena it checks."""
    walls = np.asarray(arena.walls, dtype=np.float64)
    span = walls[:, [0, 2]].max() - walls[:, [0, 2]].min(), walls[:, [1, 3]].max() - walls[:, [1, 3]].min()
    reach = 2.0 * float(np.hypot(*span)) + 1.0
    return np.array(
        [in_free_space(float(a), float(b), walls, len(walls), reach) for a, b in zip(x, y, strict=True)]
    )


def _check(case_name: str, kind: str, seed: int, n: int, duration: float, policy_kind: str) -> None:
    case = get_case(case_name)
    seq = run_seed(seed, case_name, "walls", 0)
    arena = _arena(kind, seq)
    if policy_kind == "random":
        policy = case.random_policy(rng(run_streams(seq)["policy"]))
    elif case.policy_kind == "bernoulli":
        policy = np.ones(case.policy_shape)  # always move / explore: the most wall contact
    else:
        policy = np.zeros(case.policy_shape)
        policy[:, [0, 7]] = 0.5  # hard turns
    b = Batch(case, [RunSpec(n_robots=n, policy=policy, arena=arena, seed=seq)], duration)
    x0, y0 = b.snapshot(0)["x"], b.snapshot(0)["y"]
    # every robot starts in free space, random arenas included: the engine's spawns draw from the spawn box
    # and keep only points that pass the same in_free_space test
    start_inside = _inside(arena, x0, y0)
    assert start_inside.all(), (case_name, kind, seed, "starts outside", np.flatnonzero(~start_inside))
    while not b.done:
        b.advance(100)
        snap = b.snapshot(0)
        assert np.all(np.isfinite(snap["x"])) and np.all(np.isfinite(snap["y"]))
        now_inside = _inside(arena, snap["x"], snap["y"])
        assert now_inside.all(), (case_name, kind, seed, np.flatnonzero(~now_inside))


@pytest.mark.parametrize("case_name", ["A", "B1", "B2", "C"])
@pytest.mark.parametrize("kind", ["square20", "square10", "random"])
@SETTINGS
@given(seed=st.integers(0, 2**31 - 1), policy_kind=st.sampled_from(["random", "extreme"]))
def test_no_robot_leaves_the_arena(case_name, kind, seed, policy_kind):
    duration = 60.0 if kind == "square20" else 40.0
    _check(case_name, kind, seed, n=15, duration=duration, policy_kind=policy_kind)


# 15 examples per (case, arena): 120 runs of 200 s. With 40, two of the eight pairs took 54 CPU-s (2026-12-24,
# a loaded 2-core host): about 3.6 CPU-minutes for all eight; 15 take about 1.4, so that CI runs it (make
# test-slow, beside make test-slurm).
@pytest.mark.slow
@pytest.mark.parametrize("case_name", ["A", "B1", "B2", "C"])
@pytest.mark.parametrize("kind", ["square10", "random"])
@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_no_robot_leaves_the_arena_long(case_name, kind, seed):
    _check(case_name, kind, seed, n=30, duration=200.0, policy_kind="random")
