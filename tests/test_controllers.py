"""Controllers A, B1/B2, C of the engine on hand-built configurations.

Sensing and the small rules are tested by calling the compiled functions directly (the sensing sweep of a
case's composed kernel, :mod:`swarmkit.sim.loop`); the local-state rule, decisions and the
action-versus-environment attribution by placing robots in a Batch and stepping it (the real code path),
with robot state written through the documented layout (:mod:`swarmkit.sim.kernels` for the engine's rows,
:meth:`swarmkit.sim.engine.Batch.field` for the named fields of the engine and the behaviour).
"""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import pytest

from swarmkit.cases import get_case
from swarmkit.controllers import forage as FO
from swarmkit.seeding import run_seed
from swarmkit.sim import kernels as K
from swarmkit.sim.arenas import square
from swarmkit.sim.compose import kernel
from swarmkit.sim.engine import Batch, RunSpec

SQ20 = square(20.0, "square20")
PFSM_CASE = get_case("B1")
AGG_CASE = get_case("A")
PFSM_KERNEL = kernel(PFSM_CASE.controller, PFSM_CASE.fitness)
AGG_KERNEL = kernel(AGG_CASE.controller, AGG_CASE.fitness)
#: The nest's slot in a forage run's RS (run fields are RS slots in the order the behaviour declares them).
R_NEST = FO.FORAGE.run_fields.index("nest")


def _rows(case, n):
    """Zeroed per-robot rows (F, I) and parameters of ``case``'s controller: what the pair hook is passed."""
    ctrl = case.controller
    F = np.zeros((K.F_FREE + ctrl.float_fields, n))
    I = np.zeros((K.I_FREE + ctrl.int_fields, n), np.int64)
    return F, I, ctrl.pack(case.params, f"case {case.name}")


def sense_pfsm(x, y, c, s, n, cnt, lgx, lgy, code, order):
    """The pfsm cases' sensing (counts, lattice, sector codes), as the composed kernel runs it."""
    PFSM_KERNEL.sense(x, y, c, s, n, cnt, lgx, lgy, code, order, *_rows(PFSM_CASE, n))


def sense_neighbours(x, y, n, cnt, lgx, lgy, order):
    """The aggregation case's sensing (counts and lattice only)."""
    nil = np.zeros(n)
    AGG_KERNEL.sense(x, y, nil, nil, n, cnt, lgx, lgy, np.zeros(n, np.int64), order, *_rows(AGG_CASE, n))


def one_run(case_name: str, n: int, policy: np.ndarray, duration: float = 10.0, **params: float) -> Batch:
    case = get_case(case_name)
    if params:
        case = case.with_params(**params)
    spec = RunSpec(n_robots=n, policy=policy, arena=SQ20, seed=run_seed(7, case_name, "ctl", 0))
    return Batch(case, [spec], duration)


def place(b: Batch, xs, ys, psis=None, run: int = 0) -> None:
    """Put a run's robots at given places, at rest."""
    n = len(xs)
    b.arrays.F[run, K.F_X, :n] = xs
    b.arrays.F[run, K.F_Y, :n] = ys
    b.arrays.F[run, K.F_VX, :n] = 0.0
    b.arrays.F[run, K.F_VY, :n] = 0.0
    if psis is not None:
        b.arrays.F[run, K.F_PSI, :n] = psis


def sense_codes(xs, ys, psis):
    n = len(xs)
    x = np.asarray(xs, float)
    y = np.asarray(ys, float)
    psi = np.asarray(psis, float)
    cnt = np.zeros(n, np.int64)
    code = np.zeros(n, np.int64)
    lgx = np.zeros(n)
    lgy = np.zeros(n)
    sense_pfsm(x, y, np.cos(psi), np.sin(psi), n, cnt, lgx, lgy, code, np.arange(n))
    return cnt, code, lgx, lgy


def decided_states(xs, ys, psis, dropout: float = 0.0) -> np.ndarray:
    """The local states the B1 robots placed at (xs, ys, psis) decide on at step 1, through the real engine
    (every robot decides then: its state is -1 before), with front_dropout = ``dropout``."""
    n = len(xs)
    b = one_run("B1", n, _policy_one_action(0), duration=1.0, front_dropout=dropout)
    place(b, xs, ys, psis)
    assert np.all(b.arrays.I[0, K.I_ST, :n] == -1)
    b.advance(1)
    return b.arrays.I[0, K.I_ST, :n].copy()


def state_of_robot0(xs, ys, psis, dropout: float = 0.0) -> int:
    return int(decided_states(xs, ys, psis, dropout)[0])


# --- sensing ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("bearings_deg", "state"),
    [
        ([], 0),
        ([0.0], 8),
        ([30.0], 8),
        ([-30.0], 8),  # symmetric front sector (the fix)
        ([90.0], 4),  # +90 deg = positive yaw side
        ([180.0], 2),
        ([-90.0], 1),
        ([0.0, 180.0], 10),
        ([90.0, -90.0, 179.0], 7),
        ([10.0, 100.0, 200.0, 280.0], 15),
    ],
)
@pytest.mark.parametrize("heading", [0.0, 2.0, -2.9])
def test_pfsm_state_from_bearings(bearings_deg, state, heading):
    xs, ys = [0.3], [-0.2]
    for b in bearings_deg:
        a = heading + math.radians(b)
        xs.append(0.3 + 1.2 * math.cos(a))
        ys.append(-0.2 + 1.2 * math.sin(a))
    # neighbours face away so that robot 0 is not what decides their states
    psis = [heading] + [0.0] * len(bearings_deg)
    cnt, _, _, _ = sense_codes(xs, ys, psis)
    assert cnt[0] == len(bearings_deg)
    assert state_of_robot0(xs, ys, psis) == state


@pytest.mark.parametrize(("dx", "dy"), [(1.0, 1.0), (-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)])
def test_exact_45_degree_boundaries_belong_to_no_sector(dx, dy):
    cnt, _, _, _ = sense_codes([0.0, dx], [0.0, dy], [0.0, 0.0])
    assert cnt[0] == 1 and state_of_robot0([0.0, dx], [0.0, dy], [0.0, 0.0]) == 0


def test_pfsm_range_is_strict_and_ignores_walls():
    scene = ([0.0, 1.8, 0.0], [0.0, 0.0, -1.799], [0.0, 0.0, 0.0])
    cnt, _, _, _ = sense_codes(*scene)
    assert cnt[0] == 1  # 1.8 m exactly is out of range, 1.799 m in
    assert state_of_robot0(*scene) == 1  # the one at -90 deg


def test_front_dropout_drops_only_the_negative_half():
    neg = ([0.0, 1.0], [0.0, -0.5], [0.0, 0.0])  # at about -27 deg
    assert state_of_robot0(*neg, 0.0) == 8
    assert state_of_robot0(*neg, 1.0) == 0  # lost with probability 1
    both = ([0.0, 1.0, 1.0], [0.0, -0.5, 0.5], [0.0, 0.0, 0.0])  # plus one at +27 deg
    assert state_of_robot0(*both, 1.0) == 8
    # drop-out 0.5: one batch of many 2-robot runs (each run's own random stream), all deciding at step 1
    case = get_case("B1").with_params(front_dropout=0.5)
    pol = _policy_one_action(0)
    seeds = [run_seed(9, "B1", "dropout", r) for r in range(4000)]
    b = Batch(case, [RunSpec(n_robots=2, policy=pol, arena=SQ20, seed=seed) for seed in seeds], 1.0)
    for r in range(len(seeds)):
        place(b, *neg, run=r)
    b.advance(1)
    st = b.arrays.I[:, K.I_ST, 0]
    assert set(np.unique(st).tolist()) <= {0, 8}
    kept = np.mean(st == 8)
    assert 0.45 < kept < 0.55


def test_lattice_gain_matches_the_spec_table():
    table = {
        0.5: -1.333,
        0.8: -0.583,
        1.0: -0.333,
        1.2: -0.167,
        1.4: -0.048,
        1.5: 0.0,
        1.6: 0.042,
        1.8: 0.111,
    }
    for d, g in table.items():
        assert K.lattice_gain(d) == pytest.approx(g, abs=6e-4)
    assert abs(K.lattice_gain(1.5)) < 1e-12  # equilibrium at 1.5 m


def test_lattice_vector_has_the_one_plus_one_over_n_factor():
    x = np.array([0.0, 1.0, 0.0])
    y = np.array([0.0, 0.0, 1.2])
    cnt = np.zeros(3, np.int64)
    lgx = np.zeros(3)
    lgy = np.zeros(3)
    sense_neighbours(x, y, 3, cnt, lgx, lgy, np.arange(3))
    assert list(cnt) == [2, 2, 2]  # 1.0, 1.2 and 1.56 m apart
    expect = 1.5 * np.array([K.lattice_gain(1.0), K.lattice_gain(1.2)])  # (1 + 1/2) * sum g * unit vector
    np.testing.assert_allclose([lgx[0], lgy[0]], expect, rtol=1e-12)
    cnt2 = np.zeros(2, np.int64)
    l2x = np.zeros(2)
    l2y = np.zeros(2)
    sense_neighbours(np.array([0.0, 1.0]), np.array([0.0, 0.0]), 2, cnt2, l2x, l2y, np.arange(2))
    assert l2x[0] == pytest.approx(2.0 * K.lattice_gain(1.0)) and l2x[1] == pytest.approx(-l2x[0])


def test_sensing_matches_a_direct_per_robot_computation():
    rng = np.random.default_rng(3)
    n = 25
    x, y, psi = rng.uniform(-3, 3, n), rng.uniform(-3, 3, n), rng.uniform(-4, 4, n)
    cnt, code, lgx, lgy = sense_codes(x, y, psi)
    states = decided_states(x, y, psi)
    for i in range(n):
        d = np.hypot(x - x[i], y - y[i])
        nb = (d < 1.8) & (np.arange(n) != i)
        assert cnt[i] == nb.sum()
        beta = np.arctan2(y[nb] - y[i], x[nb] - x[i])
        g = np.array([K.lattice_gain(v) for v in d[nb]])
        f = 1.0 + 1.0 / nb.sum() if nb.any() else 0.0
        np.testing.assert_allclose(
            [lgx[i], lgy[i]], [f * (g * np.cos(beta)).sum(), f * (g * np.sin(beta)).sum()]
        )
        b = np.mod(beta - psi[i], 2 * np.pi)  # the original's sector rule on wrapped bearings
        s = 0
        for j, bit in enumerate((8, 4, 2, 1)):
            if np.any(np.abs(b - j * np.pi / 2) < np.pi / 4) or (
                j == 0 and np.any(np.abs(b - 2 * np.pi) < np.pi / 4)
            ):
                s |= bit
        assert states[i] == s


def test_sensing_does_not_depend_on_the_order_it_starts_from():
    rng = np.random.default_rng(11)
    n = 40
    x, y = rng.uniform(-4, 4, n), rng.uniform(-4, 4, n)
    x[5] = x[9]  # a tie in x, broken by index
    c, s = np.cos(rng.uniform(-3, 3, n)), np.sin(rng.uniform(-3, 3, n))
    outs = []
    for start in (np.arange(n), rng.permutation(n), np.arange(n)[::-1].copy()):
        order = start.copy()
        cnt, code, lgx, lgy = np.zeros(n, np.int64), np.zeros(n, np.int64), np.zeros(n), np.zeros(n)
        sense_pfsm(x, y, c, s, n, cnt, lgx, lgy, code, order)
        keys = list(zip(x[order], order, strict=True))
        assert keys == sorted(keys)  # sorted by (x, index)
        outs.append((cnt, code, lgx, lgy, order))
    for other in outs[1:]:
        for a, b in zip(outs[0], other, strict=True):
            np.testing.assert_array_equal(a, b)  # bit-identical
    parent = np.zeros(n, np.int64)
    comps = K.n_clusters(x, y, n, parent, rng.permutation(n))
    d = np.hypot(x[:, None] - x[None], y[:, None] - y[None]) < 1.8
    assert comps == nx.number_connected_components(nx.from_numpy_array(d.astype(int)))


# --- small rules -----------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("delta", "s"),
    [
        (0.0, 15),
        (0.3, 15),
        (-0.01, 14),
        (-1 / 3 - 1e-9, 13),
        (1.0, 18),
        (-5.0, 0),
        (-50.0, 0),
        (14 / 3, 29),
        (9.0, 29),
    ],
)
def test_forage_bin(delta, s):
    assert FO.forage_bin(delta, 3.0, 15.0, 30) == s


def test_timer_cycles_with_the_decision_period():
    t = 1
    seen = []
    for _ in range(3 * 41):
        t = K.timer_advance(t, 41)
        seen.append(t)
    assert seen.count(1) == 3 and set(seen) == set(range(1, 42))


# --- case A --------------------------------------------------------------------------------------------
def test_a_stopped_robot_sends_its_transitions_to_the_environment():
    b = one_run("A", 1, np.zeros((8, 1)), duration=20.0)
    place(b, [0.0], [0.0])
    b.advance()
    c = b.counts()[0]
    assert 400 // 41 <= b.n_decisions[0] <= 400 // 41 + 2  # the first decision plus one per timer cycle
    assert c[0].sum() == 0 and c[1, 0, 0] == c.sum() == b.n_decisions[0] - 1 > 0
    assert b.arrays.F[0, K.F_X, 0] == 0.0 and b.arrays.F[0, K.F_Y, 0] == 0.0  # never moved


def test_a_moving_robot_counts_under_the_action_until_a_bounce():
    b = one_run("A", 1, np.ones((8, 1)), duration=20.0)
    place(b, [0.0], [0.0])
    b.advance()
    c = b.counts()[0]
    assert c[1].sum() == 0 and c[0, 0, 0] == c.sum() == b.n_decisions[0] - 1 > 0
    # near the wall at x = 20, moving towards it: the bounce clears `moving`, so the next decision goes to E
    b = one_run("A", 1, np.ones((8, 1)), duration=20.0)
    place(b, [19.0], [0.0])
    b.arrays.I[0, K.I_ST, 0] = 0
    b.arrays.I[0, K.I_MOVING, 0] = 1
    b.field("timer")[0, 0] = 1  # decide now (counted under "move"), next timer decision 41 steps later
    b.field("held0")[0, 0] = 0.5
    b.field("held1")[0, 0] = 0.0
    b.arrays.rng[0] = [11, 12, 13, 14]
    b.advance(1)
    # the decision drew a new direction around +x (0.5 rad noise); a probe into the wall re-randomises it
    assert b.counts()[0, 0, 0, 0] == 1
    hit = b.arrays.I[0, K.I_MOVING, 0] == 0
    b.advance(41)
    c = b.counts()[0]
    assert c.sum() == 2
    if hit:
        assert c[1, 0, 0] == 1  # the bounce diverted the next transition to E
    assert b.arrays.F[0, K.F_X, 0] < 20.0


def test_a_bounce_fires_towards_a_near_wall_and_diverts_the_next_transition():
    for seed in range(10):
        b = one_run("A", 1, np.ones((8, 1)), duration=5.0)
        place(b, [19.5], [0.0])
        b.arrays.I[0, K.I_ST, 0] = 0
        b.arrays.I[0, K.I_MOVING, 0] = 1
        b.field("timer")[0, 0] = 5  # no decision in the first step
        b.field("held0")[0, 0] = 0.5
        b.field("held1")[0, 0] = 0.0
        b.arrays.rng[0] = [seed + 1, 2, 3, 4]
        b.advance(1)
        assert b.arrays.I[0, K.I_MOVING, 0] == 0  # probe 1.8 m along +x crosses x = 20
        assert math.hypot(b.field("held0")[0, 0], b.field("held1")[0, 0]) == pytest.approx(0.5)  # same speed
        b.advance(40)  # the timer fires at T = 1, 37 steps later
        c = b.counts()[0]
        assert c.sum() == 1 and c[1, 0, 0] == 1


def test_a_state_is_clamped_to_7_and_counted():
    n = 12
    b = one_run("A", n, np.zeros((8, 1)), duration=1.0)
    ang = np.linspace(0, 2 * np.pi, n, endpoint=False)
    place(b, 0.5 * np.cos(ang), 0.5 * np.sin(ang))  # everyone sees 11 neighbours
    b.advance(1)
    assert np.all(b.arrays.I[0, K.I_ST, :n] == 7)
    assert b.n_clamped[0] == n


# --- cases B1, B2 ----------------------------------------------------------------------------------------
def _policy_one_action(a: int) -> np.ndarray:
    p = np.zeros((16, 8))
    p[:, a] = 1.0
    return p


def test_b1_transitions_go_to_the_action_in_force():
    b = one_run("B1", 1, _policy_one_action(5), duration=30.0)
    place(b, [0.0], [0.0], [0.0])
    b.advance()
    c = b.counts()[0]
    assert c.sum() == b.n_decisions[0] - 1 > 0
    assert c[5].sum() == c.sum()  # every transition under action 5, none in E


def test_b1_decision_right_after_a_kill_goes_to_the_environment():
    b = one_run("B1", 1, _policy_one_action(2), duration=5.0)
    place(b, [19.7], [0.0], [0.0])
    b.arrays.F[0, K.F_VX, 0] = 0.5  # heading into the wall at 0.5 m/s: look-ahead 0.5 m crosses x = 20
    b.arrays.I[0, K.I_ST, 0] = 0
    b.field("action")[0, 0] = 2
    b.arrays.I[0, K.I_MOVING, 0] = 1
    b.field("timer")[0, 0] = 101  # wraps to 1: decision on step 2
    b.advance(1)
    assert b.arrays.F[0, K.F_X, 0] == 19.7 and b.arrays.F[0, K.F_VX, 0] == 0.0  # killed: position kept, v = 0
    assert b.arrays.I[0, K.I_MOVING, 0] == 0
    b.advance(1)
    c = b.counts()[0]
    assert c[8, 0, 0] == 1 and c.sum() == 1


def test_b1_turn_probes_stop_and_turn_positive():
    b = one_run("B1", 1, _policy_one_action(0), duration=5.0)
    place(b, [18.5], [0.0], [0.0])  # wall 1.5 m ahead: both +-45 deg probes (1.77 m forward) cross it
    b.arrays.I[0, K.I_ST, 0] = 0
    b.field("timer")[0, 0] = 5
    b.field("held0")[0, 0] = 0.5
    b.field("held1")[0, 0] = -1.0
    b.advance(1)
    assert b.arrays.F[0, K.F_PSI, 0] == pytest.approx(0.4 * 0.05)  # omega = +0.4 whatever the action
    assert b.arrays.F[0, K.F_VX, 0] == pytest.approx(0.0)  # v_cmd = 0 from rest


def test_b2_speed_coupling_and_straight_window():
    b = one_run("B2", 1, _policy_one_action(2), duration=5.0)  # omega = -0.3: speed 0.15 m/s
    place(b, [0.0], [0.0], [0.0])
    b.field("timer")[0, 0] = 1
    b.advance(1)  # decision at T = 1 (turning window)
    assert b.field("held0")[0, 0] == pytest.approx(0.15)
    assert b.arrays.F[0, K.F_PSI, 0] == pytest.approx(-0.3 * 0.05)
    b.advance(19)  # T = 2..20 still turn
    assert b.arrays.F[0, K.F_PSI, 0] == pytest.approx(-0.3 * 0.05 * 20)
    b.advance(10)  # T > 20: straight
    assert b.arrays.F[0, K.F_PSI, 0] == pytest.approx(-0.3 * 0.05 * 20)
    assert b.field("held1")[0, 0] == 0.0


# --- case C ----------------------------------------------------------------------------------------------
def test_c_decision_at_the_nest_bins_the_food_difference():
    b = one_run("C", 1, np.zeros((30, 1)), duration=5.0)
    place(b, [3.0], [0.0], [0.0])
    nest0 = b.arrays.RS[0, R_NEST]
    b.field("nest_seen")[0, 0] = nest0 - 1.0  # the nest gained 1 food unit since this robot's last decision
    b.arrays.I[0, K.I_ST, 0] = 5
    b.field("explore")[0, 0] = 1  # previous decision: explore -> action 0
    b.field("chose")[0, 0] = 0
    b.field("timer")[0, 0] = 7
    b.advance(1)
    assert b.arrays.I[0, K.I_ST, 0] == 18  # floor(3 * 1 + 15)
    assert b.counts()[0, 0, 5, 18] == 1 and b.counts().sum() == 1
    assert b.field("explore")[0, 0] == 0  # policy 0: rest
    assert b.fitness()[0] == pytest.approx(-0.001)  # a resting robot at the nest eats 0.001 per step


def test_c_previous_rest_decision_counts_in_the_environment():
    b = one_run("C", 1, np.ones((30, 1)), duration=5.0)
    place(b, [2.0], [1.0], [0.0])
    b.field("nest_seen")[0, 0] = b.arrays.RS[0, R_NEST] + 2.0  # lost 2 units: bin floor(-6 + 15) = 9
    b.arrays.I[0, K.I_ST, 0] = 12
    b.field("explore")[0, 0] = 0
    b.field("timer")[0, 0] = 7
    b.advance(1)
    assert b.arrays.I[0, K.I_ST, 0] == 9 and b.counts()[0, 1, 12, 9] == 1
    assert b.field("explore")[0, 0] == 1


def test_c_delivery_adds_one_and_restarts_the_timer():
    b = one_run("C", 1, np.ones((30, 1)), duration=5.0)
    place(b, [3.0], [0.0], [math.pi])
    b.field("chose")[0, 0] = 1
    b.field("explore")[0, 0] = 1
    b.field("holds")[0, 0] = 1
    b.arrays.I[0, K.I_ST, 0] = 15
    b.field("timer")[0, 0] = 50
    before = b.fitness()[0]
    b.advance(1)
    assert b.fitness()[0] - before == pytest.approx(1.0)
    assert b.field("holds")[0, 0] == 0 and b.field("chose")[0, 0] == 0
    assert b.field("timer")[0, 0] == 2  # T = 1, then advanced
    b.field("nest_seen")[0, 0] = b.arrays.RS[0, R_NEST] - 1.0
    b.advance(1)  # back at the nest without a trip decision: decides now
    assert b.counts()[0, 0, 15].sum() == 1


def test_c_explorer_grabs_the_first_food_in_range_and_it_respawns():
    b = one_run("C", 1, np.ones((30, 1)), duration=5.0)
    place(b, [10.0], [10.0], [0.0])
    b.field("chose")[0, 0] = 1
    b.field("explore")[0, 0] = 1
    b.field("timer")[0, 0] = 50
    b.arrays.items[0, :, :] = 15.0  # all food far away ...
    b.arrays.items[0, :, 7] = [10.5, 10.0]  # ... except items 7 and 3, both in range
    b.arrays.items[0, :, 3] = [11.0, 10.5]
    b.advance(1)
    assert b.field("holds")[0, 0] == 1
    assert np.all(b.arrays.items[0, :, 7] == [10.5, 10.0])  # item 3 (first in list order) was taken
    assert not np.all(b.arrays.items[0, :, 3] == [11.0, 10.5])
    assert b.arrays.items.shape[2] == 100


def test_c_explore_starts_as_a_bernoulli_draw():
    case = get_case("C")
    p = np.zeros((30, 1))
    spec = RunSpec(n_robots=2000, policy=p, arena=SQ20, seed=run_seed(1, "C", "x", 0))
    b = Batch(case, [spec], 1.0)
    assert 0.46 < b.field("explore")[0].mean() < 0.54
    b0 = Batch(case.with_params(explore_initial_prob=0.0), [spec], 1.0)
    assert b0.field("explore")[0].sum() == 0


def test_c_all_robots_head_home_first():
    b = one_run("C", 5, np.ones((30, 1)), duration=10.0)
    xs = np.array([10.0, -10.0, 5.0, 0.0, 12.0])
    ys = np.array([0.0, 5.0, -12.0, 15.0, 12.0])
    place(b, xs, ys, np.arctan2(-ys, -xs) + np.array([0.9, -0.9, 0.5, 0.0, -0.3]))
    b.field("explore")[0, :5] = 0
    r0 = np.hypot(b.arrays.F[0, K.F_X, :5], b.arrays.F[0, K.F_Y, :5])
    b.advance(100)
    r1 = np.hypot(b.arrays.F[0, K.F_X, :5], b.arrays.F[0, K.F_Y, :5])
    assert np.all(r1 < r0)
