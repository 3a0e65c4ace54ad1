"""PageRank (the original's power iteration) and the fitness F_pr of paper eq. (pagerank)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from swarmkit.errors import SwarmkitError
from swarmkit.model2.estimator import TransitionModel, mean_random_policy, normalize_rows
from swarmkit.optimize.pagerank import (
    FprEvaluator,
    decode_genome,
    fpr,
    pagerank,
    pagerank_iterations,
    read_desired,
    validate_desired,
)


def stationary(P: np.ndarray) -> np.ndarray:
    """Stationary distribution of an irreducible stochastic matrix: solve π(P − I) = 0, Σπ = 1."""
    n = P.shape[0]
    a = np.vstack([(P - np.eye(n)).T, np.ones(n)])
    b = np.zeros(n + 1)
    b[-1] = 1.0
    return np.linalg.lstsq(a, b, rcond=None)[0]


def test_two_state_chain_matches_analytic():
    # P = [[1-a, a], [b, 1-b]] has stationary distribution (b, a) / (a + b)
    a, b = 0.3, 0.1
    P = np.array([[1 - a, a], [b, 1 - b]])
    np.testing.assert_allclose(pagerank(P), [b / (a + b), a / (a + b)], atol=1e-7)


def test_birth_death_chain_matches_detailed_balance():
    # reflecting random walk on 0..4 with up-probability p: π_k ∝ (p/q)^k
    p, q, n = 0.3, 0.5, 5
    P = np.zeros((n, n))
    for k in range(n):
        if k + 1 < n:
            P[k, k + 1] = p
        if k > 0:
            P[k, k - 1] = q
        P[k, k] = 1 - P[k].sum()
    expected = (p / q) ** np.arange(n)
    np.testing.assert_allclose(pagerank(P), expected / expected.sum(), atol=1e-7)


@settings(max_examples=100, deadline=None)
@given(st.integers(1, 12), st.integers(0, 2**31), st.floats(0.0, 0.8))
def test_random_irreducible_chains(n, seed, sparsity):
    """Any stochastic matrix with a positive diagonal and a spanning cycle: sums to 1, equals its
    stationary distribution."""
    rng = np.random.default_rng(seed)
    w = rng.random((n, n)) * (rng.random((n, n)) > sparsity)
    w[np.arange(n), np.arange(n)] += 0.1  # aperiodic
    w[np.arange(n), (np.arange(n) + 1) % n] += 0.1  # irreducible
    P = normalize_rows(w)
    pr = pagerank(P)
    assert pr.sum() == pytest.approx(1.0, abs=1e-12)
    assert (pr >= 0).all()
    np.testing.assert_allclose(pr, stationary(P), atol=1e-5)


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 10), st.integers(0, 2**31))
def test_unnormalised_and_leaky_matrices_still_sum_to_one(n, seed):
    """Rows are normalised first; zero rows leak mass, compensated only by the final normalisation."""
    rng = np.random.default_rng(seed)
    g = rng.random((n, n)) * 5.0
    g[rng.random(n) < 0.3] = 0.0
    g[0, 0] = max(g[0, 0], 0.5)  # at least one state keeps mass
    pr = pagerank(g)
    assert pr.sum() == pytest.approx(1.0, abs=1e-9)
    np.testing.assert_allclose(pr, pagerank(normalize_rows(g)))


def test_nilpotent_matrix_gives_zeros():
    g = np.array([[0.0, 1.0], [0.0, 0.0]])  # all mass leaks at state 1
    np.testing.assert_array_equal(pagerank(g), [0.0, 0.0])


def test_stops_at_tolerance_or_max_iter():
    P = np.array([[0.0, 1.0], [1.0, 0.0]])  # periodic from a non-uniform start never converges...
    pr, it = pagerank_iterations(P)
    assert it == 1  # ...but the uniform start is already stationary
    P = np.array([[0.99, 0.01], [0.0, 1.0]])
    _, it_tight = pagerank_iterations(P, tol=1e-12)
    _, it_loose = pagerank_iterations(P, tol=1e-4)
    assert it_loose < it_tight
    _, it = pagerank_iterations(P, tol=0.0, max_iter=7)
    assert it == 7


def test_pagerank_rejects_bad_input():
    with pytest.raises(ValueError):
        pagerank(np.ones((2, 3)))
    with pytest.raises(ValueError):
        pagerank(-np.ones((2, 2)))


def _model(seed: int, m: int, n: int) -> TransitionModel:
    rng = np.random.default_rng(seed)
    c = rng.poisson(2.0, (4, m + 1, n, n)) * (rng.random((4, m + 1, n, n)) < 0.5)
    return TransitionModel().fit(c.astype(np.int64))


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 4), st.integers(2, 8), st.integers(0, 2**31))
def test_fpr_equals_formula_on_public_G(m, n, seed):
    """The compiled kernel agrees with N·mean(PR(G_π)[des]) built from the model's public matrices."""
    model = _model(seed, m, n)
    rng = np.random.default_rng(seed + 1)
    pi = rng.random((n, m))
    if m > 1:
        pi /= pi.sum(axis=1, keepdims=True)
    obs = np.flatnonzero(model.observed_)
    if obs.size == 0:
        return
    des = rng.choice(obs, size=max(1, obs.size // 2), replace=False)
    pr = pagerank(model.G(pi)[np.ix_(obs, obs)])
    pos = {s: i for i, s in enumerate(obs)}
    expected = obs.size * np.mean([pr[pos[s]] for s in des])
    assert fpr(pi, model, des) == pytest.approx(expected, rel=1e-6, abs=1e-9)


def test_fpr_of_all_states_is_one_and_desired_validated():
    model = _model(1, 2, 5)
    pi = mean_random_policy(5, 2)
    assert fpr(pi, model, model.observed_states) == pytest.approx(1.0)
    with pytest.raises(SwarmkitError, match="empty"):
        fpr(pi, model, [])
    with pytest.raises(SwarmkitError, match="out of range"):
        fpr(pi, model, [0, 9])


def test_fpr_cache_follows_refit():
    model = _model(2, 2, 5)
    pi = mean_random_policy(5, 2)
    first = fpr(pi, model, [1, 2])
    other = _model(3, 2, 5)
    model.fit(np.concatenate([other.counts_actions_, other.counts_env_[None]])[None])
    fresh = FprEvaluator(model, [1, 2])(pi)
    assert fpr(pi, model, [1, 2]) == fresh
    assert fresh != first


def test_desired_states_without_information_are_dropped():
    c = np.zeros((1, 2, 4, 4), dtype=np.int64)
    c[0, 0, 0, 1] = c[0, 0, 1, 0] = c[0, 0, 1, 1] = 3
    model = TransitionModel().fit(c)
    ev = FprEvaluator(model, [1, 3])
    assert ev.desired.tolist() == [1] and ev.dropped.tolist() == [3]
    with pytest.raises(SwarmkitError, match="none of the desired"):
        FprEvaluator(model, [2, 3])


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 4), st.integers(0, 2**31), st.floats(0.0, 0.25))
def test_genome_evaluation_matches_decoded_policy(m, seed, eps):
    n = 6
    model = _model(seed, m, n)
    if not model.observed_.any():
        return
    ev = FprEvaluator(model, model.observed_states[:2], epsilon=eps)
    rng = np.random.default_rng(seed)
    X = rng.random((5, n * m))
    X[rng.random(X.shape) < 0.2] = 0.0
    fit = ev.genomes(X)
    for x, f in zip(X, fit, strict=True):
        pol = decode_genome(x, n, m, eps)
        assert pol.min() >= eps - 1e-15
        if m > 1:
            np.testing.assert_allclose(pol.sum(axis=1), 1.0)
        assert f == pytest.approx(ev(pol), rel=1e-9, abs=1e-12)


def test_validate_desired_forms():
    assert validate_desired([3, 1, 3], 5).tolist() == [1, 3]
    assert validate_desired(np.array([False, True, True]), 3).tolist() == [1, 2]
    with pytest.raises(SwarmkitError):
        validate_desired([1.5], 3)
    with pytest.raises(SwarmkitError):
        validate_desired([-1], 3)


def test_read_desired(tmp_path):
    good = tmp_path / "des.json"
    good.write_text(json.dumps({"case": "A", "desired": [5, 1, 2], "method": "exhaustive"}))
    assert read_desired(good, "A") == [1, 2, 5]
    with pytest.raises(SwarmkitError, match="expected case 'B1'"):
        read_desired(good, "B1")
    for doc, msg in [
        ({"case": "A", "desired": []}, "empty"),
        ({"case": "A", "desired": [8]}, "out of range"),
        ({"case": "A", "desired": ["1"]}, "integer"),
        ({"case": "A"}, "keys"),
    ]:
        f = tmp_path / "bad.json"
        f.write_text(json.dumps(doc))
        with pytest.raises(SwarmkitError, match=msg):
            read_desired(f, "A")
    with pytest.raises(SwarmkitError, match="does not exist"):
        read_desired(tmp_path / "none.json", "A")
