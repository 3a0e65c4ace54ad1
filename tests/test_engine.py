"""The batched engine: kinematics, conservation of counts, determinism, logging, validation, RNG."""

from __future__ import annotations

import math

import numba
import numpy as np
import pytest

from swarmkit.cases import get_case
from swarmkit.controllers import forage as FO
from swarmkit.errors import SwarmkitError
from swarmkit.seeding import run_seed, run_streams
from swarmkit.sim import _rng
from swarmkit.sim import kernels as K
from swarmkit.sim.arenas import square
from swarmkit.sim.engine import Batch, BatchResult, RunSpec, simulate
from swarmkit.sim.geometry import hits_wall
from swarmkit.sim.wallgrid import wall_grid

SQ20 = square(20.0, "square20")
SQ10 = square(10.0, "square10")
CASES = ("A", "B1", "B2", "C")


def specs(case_name: str, sizes, arena=SQ20, dataset: str = "eng", root: int = 3) -> list[RunSpec]:
    case = get_case(case_name)
    out = []
    for i, n in enumerate(sizes):
        seq = run_seed(root, case_name, dataset, i)
        pol = case.random_policy(np.random.default_rng(run_streams(seq)["policy"]))
        out.append(RunSpec(n_robots=n, policy=pol, arena=arena, seed=seq))
    return out


def assert_same_run(a: BatchResult, i: int, b: BatchResult, j: int) -> None:
    """Run i of a equals run j of b exactly (robots beyond the smaller padding are ignored)."""
    n = int(a.n_robots[i])
    assert n == int(b.n_robots[j])
    assert a.fitness[i] == b.fitness[j]
    np.testing.assert_array_equal(a.counts[i], b.counts[j])
    assert a.n_decisions[i] == b.n_decisions[j]
    np.testing.assert_array_equal(a.log_fitness[i], b.log_fitness[j])
    for field in ("log_x", "log_y", "log_heading", "log_state"):
        np.testing.assert_array_equal(getattr(a, field)[i, :, :n], getattr(b, field)[j, :, :n])


# --- kinematics ------------------------------------------------------------------------------------------
def test_particle_constant_command_follows_the_first_order_response():
    case = get_case("A")
    spec = RunSpec(n_robots=1, policy=np.ones((8, 1)), arena=SQ20, seed=run_seed(1, "A", "kin", 0))
    b = Batch(case, [spec], 5.0)
    b.arrays.F[0, K.F_X, 0] = 0.0
    b.arrays.F[0, K.F_Y, 0] = 0.0
    b.field("timer")[0, 0] = 2  # first decision now (no state yet); the timer fires again at step 41
    x = y = vx = vy = 0.0
    ts, vs = [], []
    for k in range(1, 41):
        b.advance(1)
        ux, uy = b.field("held0")[0, 0], b.field("held1")[0, 0]  # v_ref set at step 1, constant since
        ax, ay = 2.0 * (ux - vx), 2.0 * (uy - vy)
        vx, vy = vx + ax * 0.05, vy + ay * 0.05
        x, y = x + vx * 0.05 + 0.5 * ax * 0.05 * 0.05, y + vy * 0.05 + 0.5 * ay * 0.05 * 0.05
        # the discrete recursion, exactly
        assert (b.arrays.F[0, K.F_X, 0], b.arrays.F[0, K.F_Y, 0]) == (x, y)
        assert (b.arrays.F[0, K.F_VX, 0], b.arrays.F[0, K.F_VY, 0]) == (vx, vy)
        ts.append(k * 0.05)
        vs.append(math.hypot(vx, vy))
    assert b.n_decisions[0] == 1
    u = 0.5
    closed = u * (1.0 - np.exp(-2.0 * np.array(ts)))
    np.testing.assert_allclose(vs, u * (1.0 - 0.9 ** np.arange(1, 41)), rtol=1e-12)  # v_k = u (1 - 0.9^k)
    assert np.max(np.abs(np.array(vs) - closed)) < 0.05 * u  # first-order lag, to O(dt)
    assert vs[-1] == pytest.approx(u * (1 - math.exp(-4.0)), rel=0.03)


def test_oriented_robot_integrates_heading_after_using_it():
    case = get_case("B1")
    pol = np.zeros((16, 8))
    pol[:, 6] = 1.0  # omega = +0.7 rad/s
    spec = RunSpec(n_robots=1, policy=pol, arena=SQ20, seed=run_seed(1, "B1", "kin", 0))
    b = Batch(case, [spec], 5.0)
    b.arrays.F[0, K.F_X, 0] = b.arrays.F[0, K.F_Y, 0] = 0.0
    psi = 0.3
    b.arrays.F[0, K.F_PSI, 0] = psi
    b.field("timer")[0, 0] = 2
    x = y = vx = vy = 0.0
    for _ in range(60):
        b.advance(1)
        ux, uy = 0.5 * math.cos(psi), 0.5 * math.sin(psi)  # heading before its update
        ax, ay = 2.0 * (ux - vx), 2.0 * (uy - vy)
        vx, vy = vx + ax * 0.05, vy + ay * 0.05
        x, y = x + vx * 0.05 + 0.5 * ax * 0.05 * 0.05, y + vy * 0.05 + 0.5 * ay * 0.05 * 0.05
        psi = psi + 0.7 * 0.05
        assert b.arrays.F[0, K.F_X, 0] == pytest.approx(x, abs=1e-12)
        assert b.arrays.F[0, K.F_Y, 0] == pytest.approx(y, abs=1e-12)
        assert b.arrays.F[0, K.F_PSI, 0] == pytest.approx(psi, abs=1e-12)
    speed = math.hypot(b.arrays.F[0, K.F_VX, 0], b.arrays.F[0, K.F_VY, 0])
    assert speed < 0.5  # the velocity lags the turning heading ("skid"): never the full 0.5 m/s


# --- conservation and accounting -------------------------------------------------------------------------
@pytest.mark.parametrize("name", CASES)
def test_counts_equal_decisions_minus_first_decisions(name):
    duration = 60.0 if name == "C" else 20.0
    sizes = [1, 7, 15]
    b = Batch(get_case(name), specs(name, sizes), duration)
    b.advance()
    decided = np.array([(b.arrays.I[r, K.I_ST, :n] >= 0).sum() for r, n in enumerate(sizes)])
    c = b.counts()
    assert c.dtype == np.int64 and c.shape == (
        3,
        get_case(name).n_actions + 1,
        *(2 * (get_case(name).n_states,)),
    )
    np.testing.assert_array_equal(c.sum(axis=(1, 2, 3)), b.n_decisions - decided)
    assert np.all(c >= 0)
    assert b.n_decisions.sum() > 0


def test_first_decision_is_not_a_transition_from_state_zero():
    b = Batch(get_case("A"), specs("A", [10]), 0.05)
    b.advance()
    assert b.n_decisions[0] == 10 and b.counts().sum() == 0


# --- determinism -----------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", CASES)
def test_run_depends_only_on_its_spec(name):
    case = get_case(name)
    duration = 40.0 if name == "C" else 15.0
    runs = specs(name, [12, 5, 20, 9])
    whole = simulate(case, runs, duration)
    alone = simulate(case, [runs[2]], duration)
    assert_same_run(whole, 2, alone, 0)  # batch composition and padding
    reordered = simulate(case, [runs[3], runs[1], runs[2], runs[0]], duration)
    for i, j in ((0, 3), (1, 1), (2, 2), (3, 0)):
        assert_same_run(whole, i, reordered, j)  # position in the batch
    chunked = Batch(case, runs, duration)
    while not chunked.done:
        chunked.advance(37)  # chunking (not a multiple of the log period)
    chunked_res = chunked.result()
    for i in range(4):
        assert_same_run(whole, i, chunked_res, i)
    threads = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        single = simulate(case, runs, duration)
    finally:
        numba.set_num_threads(threads)
    for i in range(4):
        assert_same_run(whole, i, single, i)  # thread count


def test_same_seed_same_result_and_spawned_seed_is_harmless():
    case = get_case("B1")
    runs = specs("B1", [10, 10])
    a = simulate(case, runs, 10.0)
    seq = runs[0].seed
    seq.spawn(3)  # a caller already split this sequence: the engine must not see different streams
    b = simulate(case, [RunSpec(10, runs[0].policy, SQ20, seq), runs[1]], 10.0)
    for i in range(2):
        assert_same_run(a, i, b, i)
    assert not np.array_equal(a.log_x[0], a.log_x[1])  # different seeds, different runs


# --- logging and results -------------------------------------------------------------------------------
def test_log_layout_and_padding():
    case = get_case("B2")
    res = simulate(case, specs("B2", [3, 8]), 10.0)
    assert res.log_time.tolist() == pytest.approx([0.5 * k for k in range(1, 21)])
    assert res.log_x.shape == (2, 20, 8) and res.log_x.dtype == np.float32
    assert res.log_state.dtype == np.int8
    assert np.all(np.isnan(res.log_x[0, :, 3:])) and np.all(res.log_state[0, :, 3:] == -1)
    assert not np.any(np.isnan(res.log_x[1]))
    h = res.log_heading[1]
    assert np.all((h > -np.pi - 1e-6) & (h <= np.pi + 1e-6))
    assert np.all((res.log_state[1] >= 0) & (res.log_state[1] < 16))
    np.testing.assert_array_equal(res.log_fitness[:, -1], res.fitness)
    assert np.all((res.log_fitness >= 1.0) & (res.log_fitness <= np.array([3, 8])[:, None]))
    assert res.case == "B2" and res.duration == 10.0 and res.n_robots.tolist() == [3, 8]


def test_forage_logs_minus_one_before_the_first_nest_decision_and_food_change():
    case = get_case("C")
    b = Batch(case, specs("C", [10]), 30.0)
    b.advance()
    res = b.result()
    st = res.log_state[0]
    assert st[0].min() == -1  # robots spawned far from the nest have no state yet at t = 0.5 s
    for i in range(10):  # once a robot has a state it keeps one
        col = st[:, i]
        first = np.argmax(col >= 0) if np.any(col >= 0) else len(col)
        assert np.all(col[:first] == -1) and np.all(col[first:] >= 0)
    nest = b.arrays.RS[0, FO.FORAGE.run_fields.index("nest")]  # run fields are RS slots, in declared order
    assert res.fitness[0] == pytest.approx(nest - 8.0)


def test_result_before_the_end_has_the_samples_so_far():
    b = Batch(get_case("A"), specs("A", [4]), 10.0)
    b.advance(55)
    r = b.result()
    assert r.log_time.shape == (5,) and r.log_x.shape == (1, 5, 4) and not b.done
    b.advance()
    assert b.done and b.step == b.n_steps == 200


def test_log_off_keeps_no_samples():
    res = simulate(get_case("A"), specs("A", [5]), 5.0, log=False)
    assert res.log_x.shape == (1, 0, 5) and res.counts.sum() > 0


def test_set_policy_takes_effect():
    case = get_case("A")
    spec = RunSpec(n_robots=1, policy=np.zeros((8, 1)), arena=SQ20, seed=run_seed(2, "A", "pol", 0))
    b = Batch(case, [spec], 10.0)
    b.advance(60)
    x0 = b.snapshot(0)["x"].copy()
    b.advance(20)
    assert np.array_equal(b.snapshot(0)["x"], x0)  # a robot that always stops stays put
    b.set_policy(0, np.ones((8, 1)))
    b.advance(60)  # at least one timer decision (period 41)
    assert not np.array_equal(b.snapshot(0)["x"], x0)


def test_snapshot_fields():
    b = Batch(get_case("C"), specs("C", [6]), 5.0)
    b.advance(10)
    snap = b.snapshot(0)
    assert snap["x"].shape == (6,) and snap["food"].shape == (100, 2) and snap["step"] == 10
    assert snap["nest"] == pytest.approx(8.0 + snap["food_delta"])
    assert np.all(np.abs(snap["heading"]) <= np.pi)
    assert "food" not in Batch(get_case("A"), specs("A", [2]), 1.0).snapshot(0)


def test_n_clamped_counts_crowded_decisions():
    case = get_case("A")
    spec = RunSpec(n_robots=40, policy=np.zeros((8, 1)), arena=SQ10, seed=run_seed(0, "A", "crowd", 0))
    b = Batch(case, [spec], 5.0)
    ang = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    b.arrays.F[0, K.F_X] = 0.6 * np.cos(ang)
    b.arrays.F[0, K.F_Y] = 0.6 * np.sin(ang)
    b.advance()
    assert b.n_clamped[0] > 0 and b.result().log_state.max() == 7


# --- walls -----------------------------------------------------------------------------------------------
def test_wall_grid_lookup_agrees_with_testing_every_wall():
    rng = np.random.default_rng(5)
    walls = rng.uniform(-12, 12, (30, 4))
    walls[:4] = [[-20, -20, 20, -20], [20, -20, 20, 20], [20, 20, -20, 20], [-20, 20, -20, -20]]
    gm, cptr, cidx = wall_grid(walls)
    for _ in range(3000):
        p = rng.uniform(-22, 22, 2)
        ang = rng.uniform(0, 2 * np.pi)
        length = rng.uniform(0.0, 3.5)
        q = p + length * np.array([np.cos(ang), np.sin(ang)])
        want = hits_wall(p[0], p[1], q[0], q[1], walls, len(walls))
        assert K.seg_hits(p[0], p[1], q[0], q[1], walls, len(walls), gm, cptr, cidx) == want
        # the probe helpers a controller uses with its robot's cell list (docs/own-task.md, level 3)
        a0, a1 = K.cell_range(p[0], p[1], gm, cptr)
        if length <= K.WALL_CHECK_RADIUS:
            assert K.probe_hits(p[0], p[1], q[0], q[1], walls, len(walls), cidx, a0, a1) == want
        c, s = np.cos(ang), np.sin(ang)
        r = K.TURN_PROBE * K.SQRT_HALF
        either = hits_wall(
            p[0], p[1], p[0] + r * (c - s), p[1] + r * (s + c), walls, len(walls)
        ) or hits_wall(p[0], p[1], p[0] + r * (c + s), p[1] + r * (s - c), walls, len(walls))
        assert K.turn_probes_hit(p[0], p[1], c, s, walls, len(walls), cidx, a0, a1) == either


# --- random numbers --------------------------------------------------------------------------------------
def _xoshiro_ref(s: list[int], n: int) -> list[int]:
    mask = (1 << 64) - 1

    def rotl(x: int, k: int) -> int:
        return ((x << k) | (x >> (64 - k))) & mask

    out = []
    for _ in range(n):
        out.append((rotl((s[1] * 5) & mask, 7) * 9) & mask)
        t = (s[1] << 17) & mask
        s[2] ^= s[0]
        s[3] ^= s[1]
        s[1] ^= s[2]
        s[0] ^= s[3]
        s[2] ^= t
        s[3] = rotl(s[3], 45)
    return out


def test_xoshiro256starstar_matches_the_reference_algorithm():
    import numba as nb

    @nb.njit
    def draw(state, n):
        out = np.empty(n, np.uint64)
        for i in range(n):
            out[i] = _rng.next_u64(state)
        return out

    state = np.array([1, 2, 3, 4], np.uint64)
    got = draw(state, 200)
    want = _xoshiro_ref([1, 2, 3, 4], 200)
    assert [int(v) for v in got] == want
    assert want[0] == 11520  # known first output for state (1, 2, 3, 4)


def test_rng_distributions():
    import numba as nb

    @nb.njit
    def sample(state, n):
        u = np.empty(n)
        z = np.empty(n)
        k = np.empty(n, np.int64)
        c = np.empty(n, np.int64)
        w = np.array([0.2, 0.0, 0.5, 0.3])
        for i in range(n):
            u[i] = _rng.uniform(state)
            z[i] = _rng.normal(state)
            k[i] = _rng.randint_inclusive(state, 40)
            c[i] = _rng.categorical(state, w)
        return u, z, k, c

    u, z, k, c = sample(np.array([5, 6, 7, 8], np.uint64), 40000)
    assert 0.0 <= u.min() and u.max() < 1.0 and abs(u.mean() - 0.5) < 0.01
    assert abs(z.mean()) < 0.02 and abs(z.std() - 1.0) < 0.02
    assert k.min() == 0 and k.max() == 40
    freq = np.bincount(c, minlength=4) / len(c)
    np.testing.assert_allclose(freq, [0.2, 0.0, 0.5, 0.3], atol=0.01)
    assert freq[1] == 0.0


# --- validation ------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"n_robots": 0}, "n_robots"),
        ({"n_robots": 2.5}, "n_robots"),
        ({"policy": np.zeros((7, 1))}, "shape"),
        ({"policy": np.full((8, 1), np.nan)}, "non-finite"),
        ({"policy": -np.ones((8, 1))}, "negative"),
        ({"policy": 2 * np.ones((8, 1))}, "above 1"),
        ({"seed": 5}, "SeedSequence"),
    ],
)
def test_bad_run_specs_are_rejected(kwargs, match):
    base = {"n_robots": 3, "policy": np.ones((8, 1)), "arena": SQ20, "seed": run_seed(0, "A", "v", 0)}
    base.update(kwargs)
    with pytest.raises(SwarmkitError, match=match):
        Batch(get_case("A"), [RunSpec(**base)], 10.0)


def test_bad_batches_are_rejected():
    case = get_case("B1")
    good = specs("B1", [3])
    for duration in (0.0, -1.0, float("nan"), 0.01):
        with pytest.raises(SwarmkitError, match="duration"):
            Batch(case, good, duration)
    with pytest.raises(SwarmkitError, match="at least one run"):
        Batch(case, [], 10.0)
    bad = np.full((16, 8), 0.2)
    with pytest.raises(SwarmkitError, match="row 0 sums to"):
        Batch(case, [RunSpec(3, bad, SQ20, run_seed(0, "B1", "v", 0))], 10.0)
    b = Batch(case, good, 10.0)
    with pytest.raises(SwarmkitError, match="run"):
        b.set_policy(1, good[0].policy)
    with pytest.raises(SwarmkitError, match="sums to"):
        b.set_policy(0, bad)
    with pytest.raises(SwarmkitError, match="n_steps"):
        b.advance(-3)
    with pytest.raises(SwarmkitError, match="unknown controller parameter"):
        case.with_params(no_such_param=1.0)
