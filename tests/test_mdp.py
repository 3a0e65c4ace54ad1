"""The exact F_pr optimiser: equal to brute force over every vertex policy, never below the GA or a random
policy, consistent with the PageRank power iteration, and correct on the chain's class structure."""

from __future__ import annotations

import functools
import itertools

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from swarmkit.model2.estimator import TransitionModel, mean_random_policy
from swarmkit.optimize.mdp import _g_row, evaluate_chain, limiting_matrix, optimize_exact, vertex_rows
from swarmkit.optimize.optimizer import optimize_policy
from swarmkit.optimize.pagerank import FprEvaluator, decode_genome


def random_model(rng: np.random.Generator, n: int, m: int, *, dense: bool = False) -> TransitionModel:
    c = rng.integers(0, 6, size=(m + 1, n, n))
    if not dense:
        c = c * (rng.random((m + 1, n, n)) < 0.6)
    c[:-1, np.arange(n), rng.integers(0, n, size=n)] += 1  # every state has an outgoing action count
    return TransitionModel().fit(c)


def leaks(model: TransitionModel, policy: np.ndarray, eps: float) -> bool:
    """True if some observed row of G is all zero under ``policy`` (PageRank then leaks mass)."""
    obs = model._obs_idx
    return any(
        _g_row(policy[s], model._A_obs[:, i], model._E_obs[i], model._alpha_obs[i], eps).sum() == 0
        for i, s in enumerate(obs)
    )


def brute_force(model: TransitionModel, desired: list[int], eps: float) -> float:
    """Best F_pr over every deterministic vertex policy that does not leak."""
    n, m = model.n_states_, model.n_actions_
    ev = FprEvaluator(model, desired, epsilon=eps)
    vertices = vertex_rows(m)
    best = -np.inf
    for combo in itertools.product(range(len(vertices)), repeat=n):
        genome = np.concatenate([vertices[k] for k in combo])
        if not leaks(model, decode_genome(genome, n, m, eps), eps):
            best = max(best, float(ev.genomes(genome[None])[0]))
    return best


#: The brute-force seeds, and how many of them may be models where the optimiser claims no exact optimum
#: (a periodic optimal chain, or a state that leaks under every policy: ``caveats``; those seeds skip). Today
#: 2 of 40 (seeds 3 and 11, periodic); more than MAX_NOT_EXACT fails test_few_brute_force_seeds_are_skipped,
#: so a change that made the optimiser hedge everywhere cannot pass as a column of skips.
BRUTE_FORCE_SEEDS = range(40)
MAX_NOT_EXACT = 4


@functools.cache
def _small_problem(seed: int):
    """(model, desired, epsilon, optimize_exact's result) of brute-force seed ``seed`` (computed once)."""
    rng = np.random.default_rng(seed)
    n, m = int(rng.integers(2, 5)), int(rng.integers(1, 4))
    model = random_model(rng, n, m)
    obs = model.observed_states
    desired = sorted(rng.choice(obs, size=int(rng.integers(1, len(obs) + 1)), replace=False).tolist())
    eps = 0.05 if seed % 4 == 0 else 0.0
    return model, desired, eps, optimize_exact(model, desired, epsilon=eps)


def test_few_brute_force_seeds_are_skipped():
    not_exact = [s for s in BRUTE_FORCE_SEEDS if _small_problem(s)[3].caveats]
    assert len(not_exact) <= MAX_NOT_EXACT, f"{len(not_exact)} of 40 seeds not claimed exact: {not_exact}"


@pytest.mark.parametrize("seed", BRUTE_FORCE_SEEDS)
def test_exact_equals_brute_force_on_small_random_models(seed):
    model, desired, eps, res = _small_problem(seed)
    n, m = model.n_states_, model.n_actions_
    rng = np.random.default_rng([seed, 1])
    if res.caveats:  # periodic optimum or a state that leaks under every policy: not claimed exact
        pytest.skip(f"not exact here (counted: test_few_brute_force_seeds_are_skipped): {res.caveats}")
    assert res.fitness == pytest.approx(res.fitness_mdp, abs=1e-6)
    assert res.fitness >= brute_force(model, desired, eps) - 1e-7
    # ... and no stochastic policy does better (random policies, without leaks)
    ev = FprEvaluator(model, desired, epsilon=eps)
    genomes = rng.random((300, n * m))
    ok = [not leaks(model, decode_genome(g, n, m, eps), eps) for g in genomes]
    if any(ok):
        assert res.fitness >= ev.genomes(genomes[ok]).max() - 1e-7


@pytest.mark.parametrize("m", [1, 3])
def test_exact_is_at_least_the_ga(m):
    rng = np.random.default_rng(m)
    for _ in range(5):
        model = random_model(rng, 6, m, dense=True)
        desired = [4, 5]
        ga = optimize_policy(model, desired, seed=1, generations=80, method="ga", progress=False)
        ex = optimize_policy(model, desired, seed=1, method="exact", progress=False)
        assert ex.method == "exact" and not ex.caveats and ex.logbook == []
        assert ex.fitness >= ga.fitness - 1e-9


def test_pinned_rows_are_kept():
    rng = np.random.default_rng(3)
    model = random_model(rng, 5, 3, dense=True)
    row = np.array([0.2, 0.3, 0.5])
    res = optimize_exact(model, [3, 4], pinned={0: row, 2: row})
    np.testing.assert_array_equal(res.policy[0], row)
    np.testing.assert_array_equal(res.policy[2], row)
    # every other row is a vertex: one action with probability 1
    others = res.policy[[1, 3, 4]]
    assert set(np.unique(others)) <= {0.0, 1.0} and (others.sum(axis=1) == 1).all()


def test_unobserved_states_keep_the_training_policy():
    c = np.zeros((3, 4, 4), dtype=np.int64)  # 2 actions, state 3 never seen
    c[0, 0, 1] = c[0, 1, 2] = c[0, 2, 0] = 5
    c[1, 0, 0] = c[1, 1, 1] = c[1, 2, 2] = 5
    model = TransitionModel().fit(c)
    res = optimize_exact(model, [2])
    np.testing.assert_array_equal(res.policy[3], mean_random_policy(4, 2)[3])


def test_one_action_with_alpha_one_leaves_out_the_leaking_candidate():
    # one action, no environment counts: pi_s = 0 would give an all-zero row (a leak), pi_s > 0 the A row
    c = np.zeros((2, 3, 3), dtype=np.int64)
    c[0] = [[1, 4, 0], [0, 1, 4], [4, 0, 1]]
    model = TransitionModel().fit(c)
    res = optimize_exact(model, [2])
    assert res.leak_candidates == [0, 1, 2]
    assert (res.policy[:, 0] == 1.0).all()
    assert res.exact


def test_periodic_optimum_is_flagged():
    c = np.zeros((2, 2, 2), dtype=np.int64)
    c[0, 0, 1] = c[0, 1, 0] = 3  # one action that flips between two states
    model = TransitionModel().fit(c)
    res = optimize_exact(model, [1])
    assert any("periodic" in text for text in res.caveats)


# ---------------------------------------------------------------------- Markov-chain algebra
@st.composite
def stochastic(draw):
    n = draw(st.integers(1, 6))
    w = np.array(draw(st.lists(st.floats(0, 1), min_size=n * n, max_size=n * n))).reshape(n, n)
    w[np.arange(n), np.arange(n)] += 1e-3  # no empty row
    return w / w.sum(axis=1, keepdims=True)


@settings(max_examples=60, deadline=None)
@given(stochastic())
@example(np.array([[1.0, 0.0], [1.33560665e-14, 1.0]]) / np.array([[1.0], [1.0 + 1.33560665e-14]]))
def test_limiting_matrix_is_the_cesaro_limit(P):
    """(The example: a state that leaves with probability 1e-14; 1 − P_ii lost every digit before.)"""
    star = limiting_matrix(P)
    np.testing.assert_allclose(star.sum(axis=1), 1.0, atol=1e-9)  # row-stochastic
    np.testing.assert_allclose(star @ P, star, atol=1e-8)  # stationary
    np.testing.assert_allclose(P @ star, star, atol=1e-8)
    np.testing.assert_allclose(star @ star, star, atol=1e-8)  # idempotent


@settings(max_examples=40, deadline=None)
@given(stochastic(), st.integers(0, 2**31 - 1))
def test_gain_and_bias_solve_the_evaluation_equations(P, seed):
    r = np.random.default_rng(seed).random(P.shape[0])
    g, h = evaluate_chain(P, r)
    n = P.shape[0]
    np.testing.assert_allclose((np.eye(n) - P) @ g, 0.0, atol=1e-8)
    np.testing.assert_allclose(g + (np.eye(n) - P) @ h, r, atol=1e-8)
