"""Model 2 (transition model): estimates, H_π / G_π as the paper and the original build them, persistence."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from swarmkit.errors import SwarmkitError
from swarmkit.model2.estimator import TransitionModel, convergence, mean_random_policy, normalize_rows


def sparse_counts(rng: np.random.Generator, n_runs: int, n_actions: int, n_states: int, p: float = 0.3):
    """Per-run counts with many zeros (some whole rows empty), as real data has."""
    mask = rng.random((n_runs, n_actions + 1, n_states, n_states)) < p
    return (rng.poisson(3.0, mask.shape) * mask).astype(np.int64)


counts_strategy = st.tuples(st.integers(1, 4), st.integers(1, 4), st.integers(1, 7), st.integers(0, 2**31))


@settings(max_examples=60, deadline=None)
@given(counts_strategy)
def test_fit_conserves_counts_and_normalises(shape):
    n_runs, m, n, seed = shape
    rng = np.random.default_rng(seed)
    c = sparse_counts(rng, n_runs, m, n)
    model = TransitionModel().fit(c)
    # counts are conserved: the model holds exactly the per-run sum, actions and environment apart
    assert model.counts_actions_.sum() + model.counts_env_.sum() == c.sum()
    np.testing.assert_array_equal(model.counts_actions_, c[:, :m].sum(axis=0))
    np.testing.assert_array_equal(model.counts_env_, c[:, m].sum(axis=0))
    assert model.n_runs_ == n_runs
    # rows of A_k and E are distributions where there is data and stay zero where there is none
    for mat, cnt in [*zip(model.A_, model.counts_actions_, strict=True), (model.E_, model.counts_env_)]:
        has = cnt.sum(axis=1) > 0
        np.testing.assert_allclose(mat.sum(axis=1)[has], 1.0)
        assert not mat[~has].any()
    h = model.counts_actions_.sum(axis=(0, 2))
    e = model.counts_env_.sum(axis=1)
    for s in range(n):
        expected = h[s] / (h[s] + e[s]) if h[s] + e[s] > 0 else 0.0
        assert model.alpha_[s] == pytest.approx(expected)
    occurs = c.sum(axis=(0, 1, 2)) + c.sum(axis=(0, 1, 3))
    np.testing.assert_array_equal(model.observed_, occurs > 0)


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 8), st.integers(0, 2**31))
def test_H_single_action_rows_sum_to_policy(n, seed):
    """M = 1: no normalisation, so row s of H_π sums to π(s) where Â_s has data, else 0 (original §4.1)."""
    rng = np.random.default_rng(seed)
    model = TransitionModel().fit(sparse_counts(rng, 2, 1, n))
    pi = rng.random((n, 1))
    pi[rng.random(n) < 0.3] = 0.0
    h = model.H(pi)
    has = model.A_[0].sum(axis=1) > 0
    np.testing.assert_allclose(h.sum(axis=1), np.where(has, pi[:, 0], 0.0), atol=1e-12)
    # and entrywise it is diag(pi) A
    np.testing.assert_allclose(h, pi[:, :1] * model.A_[0])


@settings(max_examples=60, deadline=None)
@given(st.integers(2, 8), st.integers(1, 8), st.integers(0, 2**31))
def test_H_several_actions_stochastic_where_any_action_has_data(m, n, seed):
    """M > 1: H_π = rn(Σ_k diag(π_k) Â_k): stochastic rows wherever a chosen action has data, else 0."""
    rng = np.random.default_rng(seed)
    model = TransitionModel().fit(sparse_counts(rng, 2, m, n, p=0.2))
    pi = rng.random((n, m))
    pi[rng.random((n, m)) < 0.3] = 0.0
    pi /= np.where(pi.sum(axis=1, keepdims=True) > 0, pi.sum(axis=1, keepdims=True), 1.0)
    h = model.H(pi)
    reachable = (pi * (model.A_.sum(axis=2).T > 0)).sum(axis=1) > 0
    np.testing.assert_allclose(h.sum(axis=1), np.where(reachable, 1.0, 0.0), atol=1e-12)
    expected = normalize_rows(np.einsum("sk,ksj->sj", pi, model.A_))
    np.testing.assert_allclose(h, expected)


def test_G_mixes_H_and_E_with_alpha():
    rng = np.random.default_rng(3)
    model = TransitionModel().fit(sparse_counts(rng, 5, 3, 6, p=0.5))
    pi = mean_random_policy(6, 3)
    g = model.G(pi)
    a = model.alpha_[:, None]
    np.testing.assert_allclose(g, a * model.H(pi) + (1 - a) * model.E_)
    # rows with data on both sides are distributions (a convex mix of two)
    both = (model.H(pi).sum(axis=1) > 0) & (model.E_.sum(axis=1) > 0)
    np.testing.assert_allclose(g.sum(axis=1)[both], 1.0)


def test_alpha_nan_to_num_semantics():
    """α = 1 where only actions were seen, 0 where only the environment was, 0 where nothing was."""
    c = np.zeros((2, 3, 3), dtype=np.int64)
    c[0, 0, 1] = 4  # state 0: actions only
    c[1, 1, 0] = 2  # state 1: environment only; state 2: never an origin
    model = TransitionModel().fit(c)
    np.testing.assert_array_equal(model.alpha_, [1.0, 0.0, 0.0])
    assert model.observed_.tolist() == [True, True, False]
    assert model.unobserved == [2]


def test_partial_fit_equals_fit_on_all_runs():
    rng = np.random.default_rng(4)
    c = sparse_counts(rng, 6, 2, 5)
    a = TransitionModel().fit(c)
    b = TransitionModel().fit(c[:2]).partial_fit(c[2:])
    np.testing.assert_array_equal(a.counts_actions_, b.counts_actions_)
    np.testing.assert_array_equal(a.A_, b.A_)
    np.testing.assert_array_equal(a.alpha_, b.alpha_)
    assert b.n_runs_ == 6


@pytest.mark.parametrize(
    "bad",
    [
        np.zeros((2, 3, 3)).astype(np.int64)[0],  # 2-D
        np.zeros((1, 1, 3, 3), dtype=np.int64),  # no environment slot
        np.zeros((1, 2, 3, 4), dtype=np.int64),  # not square
        -np.ones((1, 2, 3, 3), dtype=np.int64),  # negative
        np.full((1, 2, 3, 3), np.nan),  # NaN
    ],
)
def test_bad_counts_rejected(bad):
    with pytest.raises(SwarmkitError):
        TransitionModel().fit(bad)


def test_case_shape_checked():
    with pytest.raises(SwarmkitError, match="case A"):
        TransitionModel(case="A").fit(np.zeros((1, 9, 16, 16), dtype=np.int64))


def test_bad_policy_rejected():
    model = TransitionModel().fit(sparse_counts(np.random.default_rng(0), 1, 2, 4))
    with pytest.raises(SwarmkitError, match="shape"):
        model.H(np.full((4, 3), 1 / 3))
    for bad in (1.5, -0.1, np.nan, np.inf):
        with pytest.raises(SwarmkitError, match=r"\[0, 1\]"):
            model.H(np.full((4, 2), bad))


def test_save_load_roundtrip_and_case_rejection(tmp_path):
    rng = np.random.default_rng(5)
    model = TransitionModel(case="A").fit(sparse_counts(rng, 3, 1, 8))
    path = tmp_path / "model2.json"
    npz = model.save(path)
    assert npz == tmp_path / "model2.npz" and npz.is_file()
    meta = json.loads(path.read_text())
    assert meta["case"] == "A" and meta["n_states"] == 8 and meta["unobserved"] == model.unobserved
    back = TransitionModel.load(path, case="A")
    np.testing.assert_array_equal(back.counts_actions_, model.counts_actions_)
    np.testing.assert_array_equal(back.A_, model.A_)
    np.testing.assert_array_equal(back.alpha_, model.alpha_)
    assert back.case == "A" and back.n_runs_ == 3
    with pytest.raises(SwarmkitError, match="expected case 'B1'"):
        TransitionModel.load(path, case="B1")
    # the same counts always give the same bytes (stable hashes for the workflow)
    first = npz.read_bytes()
    model.save(path)
    assert npz.read_bytes() == first


def test_load_rejects_tampered_counts(tmp_path):
    rng = np.random.default_rng(6)
    path = tmp_path / "m.json"
    TransitionModel(case="A").fit(sparse_counts(rng, 2, 1, 8)).save(path)
    TransitionModel(case="A").fit(sparse_counts(rng, 2, 1, 8)).save(tmp_path / "other.json")
    (tmp_path / "m.npz").write_bytes((tmp_path / "other.npz").read_bytes())
    with pytest.raises(SwarmkitError, match="does not match"):
        TransitionModel.load(path)
    with pytest.raises(SwarmkitError, match="does not exist"):
        TransitionModel.load(tmp_path / "missing.json")
    (tmp_path / "junk.json").write_text("{not json")
    with pytest.raises(SwarmkitError, match="not readable JSON"):
        TransitionModel.load(tmp_path / "junk.json")


def test_convergence_ends_at_zero_and_matches_running_estimate():
    rng = np.random.default_rng(7)
    c = sparse_counts(rng, 10, 2, 4, p=0.6)
    conv = convergence(c)
    assert conv.diff.shape == (10, len(conv.entries))
    np.testing.assert_allclose(conv.diff[-1], 0.0)
    final = TransitionModel().fit(c).A_
    # every reported entry has a positive final value; all such entries are reported
    assert all(final[k, i, j] > 0 for k, i, j in conv.entries)
    assert len(conv.entries) == int((final > 0).sum())
    # value after 3 runs minus the final one, for one entry, by hand
    k, i, j = conv.entries[0]
    three = TransitionModel().fit(c[:3]).A_[k, i, j]
    col = 0
    assert conv.diff[2, col] == pytest.approx(three - final[k, i, j])
    only0 = convergence(c, action=0)
    assert set(only0.entries[:, 0].tolist()) == {0}
    with pytest.raises(SwarmkitError):
        convergence(c, action=5)
    with_env = convergence(c, environment=True)
    final_e = TransitionModel().fit(c).E_
    assert (with_env.entries[:, 0] == -1).sum() == int((final_e > 0).sum())
    frame = with_env.to_frame()
    assert len(frame) == 10 * len(with_env.entries)
    row = frame[
        (frame.runs_seen == 3) & (frame.action == k) & (frame.from_state == i) & (frame.to_state == j)
    ]
    assert row["diff"].item() == pytest.approx(three - final[k, i, j])


@settings(max_examples=30, deadline=None)
@given(arrays(np.int64, (3, 2, 3, 3), elements=st.integers(0, 5)))
def test_G_never_negative_and_rows_at_most_one(c):
    model = TransitionModel().fit(c)
    g = model.G(np.full((3, 1), 0.7))
    assert (g >= 0).all()
    assert (g.sum(axis=1) <= 1 + 1e-12).all()
