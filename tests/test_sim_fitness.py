"""The engine's fitness-only path (swarmkit.sim.fitness) and C's food grid: same values as the full log."""

from __future__ import annotations

import numba
import numpy as np
import pytest

from swarmkit.cases import get_case
from swarmkit.errors import SwarmkitError
from swarmkit.seeding import run_seed, run_streams
from swarmkit.sim import kernels as K
from swarmkit.sim.arenas import make_arena, square
from swarmkit.sim.engine import Batch, RunSpec, simulate
from swarmkit.sim.fitness import fitness_result, simulate_fitness

CASES = ("A", "B1", "B2", "C")


def specs(case_name: str, sizes, arena_spec: str = "square20") -> list[RunSpec]:
    case = get_case(case_name)
    out = []
    for i, n in enumerate(sizes):
        seq = run_seed(11, case_name, "fit", i)
        streams = run_streams(seq)
        pol = case.random_policy(np.random.default_rng(streams["policy"]))
        arena = make_arena(arena_spec, np.random.default_rng(streams["arena"]))
        out.append(RunSpec(n_robots=n, policy=pol, arena=arena, seed=seq))
    return out


@pytest.mark.parametrize("name", CASES)
def test_fitness_only_equals_the_full_log_bit_for_bit(name):
    case = get_case(name)
    duration = 60.0 if name == "C" else 20.0
    runs = specs(name, [10, 19, 14], "random" if name in ("A", "C") else "square20")
    full = simulate(case, runs, duration)
    fit = simulate_fitness(case, runs, duration, fitness_log=True, counts=True)
    np.testing.assert_array_equal(fit.fitness, full.fitness)
    np.testing.assert_array_equal(fit.log_time, full.log_time)
    np.testing.assert_array_equal(fit.log_fitness, full.log_fitness)
    np.testing.assert_array_equal(fit.counts, full.counts)
    np.testing.assert_array_equal(fit.n_decisions, full.n_decisions)
    np.testing.assert_array_equal(fit.n_robots, [10, 19, 14])
    bare = simulate_fitness(case, runs, duration)
    np.testing.assert_array_equal(bare.fitness, full.fitness)
    assert bare.log_time is None and bare.log_fitness is None and bare.counts is None


def test_fitness_only_is_independent_of_chunking_and_threads():
    case = get_case("C")
    runs = specs("C", [12, 19, 10, 15])
    whole = simulate_fitness(case, runs, 80.0, fitness_log=True, counts=True)
    assert np.any(whole.fitness != 0.0)
    chunked = Batch(case, runs, 80.0, log=False, fitness_log=True)
    while not chunked.done:
        chunked.advance(333)
    part = fitness_result(chunked, counts=True)
    threads = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        single = simulate_fitness(case, runs, 80.0, fitness_log=True, counts=True)
    finally:
        numba.set_num_threads(threads)
    for other in (part, single):
        np.testing.assert_array_equal(other.fitness, whole.fitness)
        np.testing.assert_array_equal(other.log_fitness, whole.log_fitness)
        np.testing.assert_array_equal(other.counts, whole.counts)


@pytest.mark.parametrize("name", ["A", "B2", "C"])
def test_state_histogram_counts_the_logged_states(name):
    """The per-sample state histogram is the per-robot log's state column counted per instant, in any
    chunking; it changes no result."""
    case = get_case(name)
    runs = specs(name, [10, 19, 14])
    duration = 60.0 if name == "C" else 20.0
    full = simulate(case, runs, duration)
    fit = simulate_fitness(case, runs, duration, counts=True, state_hist=True)
    expect = np.zeros((len(runs), full.log_state.shape[1], case.n_states), np.int64)
    for r in range(len(runs)):
        for t in range(full.log_state.shape[1]):
            st = full.log_state[r, t]
            expect[r, t] = np.bincount(st[st >= 0], minlength=case.n_states)
    np.testing.assert_array_equal(fit.state_hist, expect)
    np.testing.assert_array_equal(fit.log_fitness, full.log_fitness)
    np.testing.assert_array_equal(fit.fitness, full.fitness)
    np.testing.assert_array_equal(fit.counts, full.counts)
    chunked = Batch(case, runs, duration, log=False, state_hist=True)
    while not chunked.done:
        chunked.advance(77)
        assert chunked.state_histogram().shape[1] == chunked.step // K.LOG_EVERY
    np.testing.assert_array_equal(chunked.state_histogram(), expect)
    with pytest.raises(SwarmkitError, match="state_hist=True"):
        Batch(case, runs, duration, log=False).state_histogram()
    assert simulate_fitness(case, runs, 1.0).state_hist is None


def test_fitness_only_keeps_no_robot_log():
    batch = Batch(get_case("B1"), specs("B1", [15]), 10.0, log=False, fitness_log=True)
    batch.advance()
    res = batch.result()
    assert res.log_x.shape == (1, 0, 15) and res.log_fitness.shape == (1, 20)
    assert np.all(np.isfinite(res.log_fitness))
    off = Batch(get_case("B1"), specs("B1", [15]), 10.0, log=False)
    assert off.fitness_log() is None


@numba.njit
def _brute_first(x, y, fx, fy, rf2, taken, stepno):
    """The engine's former scan of every item (compiled, so that its rounding is the kernel's)."""
    for f in range(fx.size):
        fdx = fx[f] - x
        fdy = fy[f] - y
        if fdx * fdx + fdy * fdy < rf2 and taken[f] != stepno:
            return f
    return -1


@pytest.mark.parametrize("rf", [1.8, 0.3, 0.0, 50.0])
def test_food_grid_finds_the_same_item_as_a_full_scan(rf):
    gen = np.random.default_rng(5)
    n_food = 100
    sbox = np.array([-9.0, 9.0, -9.0, 9.0])
    fx = gen.uniform(-9.0, 9.0, n_food)
    fy = gen.uniform(-9.0, 9.0, n_food)
    fx[:10] = np.round(fx[:10] / 1.8) * 1.8  # items on cell boundaries
    fg = np.zeros(5)
    head = np.empty(K.ITEM_GRID_MAX**2, np.int64)
    nxt = np.empty(n_food, np.int64)
    fcell = np.empty(n_food, np.int64)
    K.item_grid_build(fx, fy, n_food, sbox, rf, fg, head, nxt, fcell)
    taken = np.zeros(n_food, np.int64)
    rf2 = rf * rf
    for k in range(3000):
        if k % 50 == 0:  # move some items, as respawns do
            for f in gen.integers(0, n_food, 5):
                fx[f], fy[f] = gen.uniform(-9.0, 9.0, 2)
                K.item_move(f, fx[f], fy[f], fg, head, nxt, fcell)
        taken[gen.integers(0, n_food, 20)] = k  # some items taken this step
        if k % 3 == 0:  # robots near an item, at about the pick-up distance
            f = int(gen.integers(0, n_food))
            ang = gen.uniform(0, 2 * np.pi)
            d = rf * gen.choice([1.0 - 1e-12, 1.0, 1.0 + 1e-12, gen.uniform(0, 1)])
            x, y = fx[f] + d * np.cos(ang), fy[f] + d * np.sin(ang)
        else:
            x, y = gen.uniform(-12.0, 12.0, 2)  # also outside the box
        got = K.item_first(x, y, np.stack([fx, fy]), rf2, taken, k, fg, head, nxt)
        assert got == _brute_first(x, y, fx, fy, rf2, taken, k)


def test_benchmark_tables_are_those_of_the_full_log():
    from swarmkit import seeding
    from swarmkit.evaluate.benchmark import benchmark_policies

    case = get_case("B2")
    pols = [case.random_policy(np.random.default_rng(k)) for k in range(2)]
    table = benchmark_policies(
        case, pols, runs_per_policy=2, n_robots=12, duration=10.0, root_seed=4, series="s", progress=False
    )
    runs = []
    for j in range(4):
        seq = seeding.run_seed(4, "B2", "benchmark/s", j)
        arena = make_arena("square20", seeding.rng(seeding.run_streams(seq)["arena"]))
        runs.append(RunSpec(n_robots=12, policy=pols[j // 2], arena=arena, seed=seq))
    full = simulate(case, runs, 10.0)
    np.testing.assert_array_equal(table["fitness"].to_numpy(), full.log_fitness.reshape(-1))
    np.testing.assert_array_equal(table["time"].to_numpy(), np.tile(full.log_time, 4).astype(np.float32))


def test_square_arena_runs_find_food():
    """Sanity of the food grid in a real run: C's explorers pick items up (the nest level rises)."""
    case = get_case("C")
    pol = np.ones(case.policy_shape)  # always explore
    runs = [RunSpec(15, pol, square(20.0), run_seed(1, "C", "food", i)) for i in range(2)]
    res = simulate_fitness(case, runs, 200.0)
    assert np.all(res.fitness > 0.0)


# --- the optional heading rotation (trig_resync > 1): bits change, the statistics do not -------------------
@pytest.mark.parametrize("name", ["B1", "B2", "C"])
def test_heading_rotation_keeps_the_fitness_distribution(name):
    """trig_resync=20 (cos/sin of the headings rotated between exact recomputations) against the exact path,
    same 300 runs of 200 s (C 300 s): rounding-level differences in cos/sin flip a decision in few runs
    (measured: under 1 % of B's runs end with a different F_g(T), 14 % of C's, whose nest level couples every
    robot's decisions), and the F_g(T) distribution does not move
    (mean within 4 standard errors; two-sample Kolmogorov-Smirnov distance below its 0.1 % critical value,
    1.95 sqrt(2 / n))."""
    case = get_case(name)
    duration = 300.0 if name == "C" else 200.0
    runs = specs(name, [10 + (i % 10) for i in range(300)])
    a = simulate_fitness(case, runs, duration).fitness
    b = simulate_fitness(case, runs, duration, trig_resync=20).fitness
    assert np.mean(a != b) < (0.3 if name == "C" else 0.05)
    se = np.sqrt(a.var(ddof=1) / a.size + b.var(ddof=1) / b.size)
    assert abs(a.mean() - b.mean()) < 4 * se
    grid = np.union1d(a, b)
    cdf_a = np.searchsorted(np.sort(a), grid, "right")
    cdf_b = np.searchsorted(np.sort(b), grid, "right")
    assert np.max(np.abs(cdf_a - cdf_b)) / a.size < 1.95 * np.sqrt(2.0 / a.size)


def test_heading_rotation_is_used():
    """The option changes bits somewhere (else the test above would compare a path with itself): over long
    runs some F_g(t) curves differ."""
    case = get_case("B1")
    runs = specs("B1", [15] * 40)
    a = simulate_fitness(case, runs, 400.0, fitness_log=True).log_fitness
    b = simulate_fitness(case, runs, 400.0, fitness_log=True, trig_resync=20).log_fitness
    assert not np.array_equal(a, b)


def test_heading_rotation_is_independent_of_chunking_and_threads():
    case = get_case("B2")
    runs = specs("B2", [12, 19, 10])
    whole = simulate_fitness(case, runs, 30.0, counts=True, trig_resync=20)
    chunked = Batch(case, runs, 30.0, log=False, trig_resync=20)
    while not chunked.done:
        chunked.advance(7)
    part = fitness_result(chunked, counts=True)
    threads = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        single = simulate_fitness(case, runs, 30.0, counts=True, trig_resync=20)
    finally:
        numba.set_num_threads(threads)
    for other in (part, single):
        np.testing.assert_array_equal(other.fitness, whole.fitness)
        np.testing.assert_array_equal(other.counts, whole.counts)


def test_heading_rotation_is_accurate():
    gen = np.random.default_rng(3)
    psi = gen.uniform(-np.pi, np.pi, 10000)  # small |psi|: psi + d itself rounds to ~4e-16
    d = gen.uniform(-K.TRIG_SMALL, K.TRIG_SMALL, 10000)
    for p, dd in zip(psi, d, strict=True):
        c, s = K.rotate(np.cos(p), np.sin(p), dd)
        assert abs(c - np.cos(p + dd)) < 2e-15 and abs(s - np.sin(p + dd)) < 2e-15


def test_trig_resync_must_be_a_whole_number():
    with pytest.raises(SwarmkitError, match="trig_resync"):
        Batch(get_case("B1"), specs("B1", [3]), 1.0, trig_resync=0)
