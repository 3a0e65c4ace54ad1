"""Blind-spot states: the effect statistic, its bootstrap, the evidence file, and pinning in the optimiser."""

from __future__ import annotations

import json

import numpy as np
import pytest

from swarmkit.errors import SwarmkitError
from swarmkit.model2.estimator import TransitionModel, mean_random_policy
from swarmkit.optimize import ga
from swarmkit.optimize.blindspots import ActionEvidence, action_evidence, effect_size
from swarmkit.optimize.optimizer import optimize_policy


def runs_with_blind_state(n_runs: int = 40, seed: int = 0) -> np.ndarray:
    """Per-run counts (R, 3 actions + env, 3 states): in state 0 every action has the same next-state
    distribution; in states 1 and 2 action 0 goes up and the others go down."""
    rng = np.random.default_rng(seed)
    c = np.zeros((n_runs, 4, 3, 3), dtype=np.int64)
    for r in range(n_runs):
        for k in range(3):
            c[r, k, 0] = rng.multinomial(200, [0.8, 0.2, 0.0])
            up = [0.0, 0.2, 0.8] if k == 0 else [0.8, 0.2, 0.0]
            c[r, k, 1] = rng.multinomial(100, up)
            c[r, k, 2] = rng.multinomial(100, [0.0, 0.3, 0.7] if k == 0 else [0.5, 0.5, 0.0])
    return c


def test_effect_size_of_hand_built_rows():
    # state 0: identical rows (D = 0); state 1: disjoint rows of equal weight (D = 1/2 for each vs pooled)
    c = np.zeros((2, 2, 2))
    c[0, 0] = [5, 5]
    c[1, 0] = [10, 10]
    c[0, 1] = [10, 0]
    c[1, 1] = [0, 10]
    np.testing.assert_allclose(effect_size(c), [0.0, 0.5])


def test_effect_size_needs_two_actions():
    c = np.zeros((2, 2, 2))
    c[0, 0] = [3, 1]  # only action 0 seen in state 0; nothing in state 1
    assert np.isnan(effect_size(c)).all()


def test_blind_state_found_and_others_not():
    ev = action_evidence(runs_with_blind_state(), seed=1, n_boot=100)
    assert ev.blind_spots(0.05) == [0]
    assert ev.upper[0] < 0.05 < ev.upper[1]
    assert ev.effect[0] < 0.05 and ev.effect[1] > 0.5  # actions: no effect in 0, a large one in 1
    assert ev.decisions.tolist() == [40 * 600, 40 * 300, 40 * 300]


def test_one_action_cases_have_no_blind_spots():
    c = runs_with_blind_state()[:, [0, 3]]  # keep one action and the environment
    ev = action_evidence(c, seed=1, n_boot=20)
    assert ev.blind_spots(0.5) == [] and np.isnan(ev.effect).all()


def test_rare_state_is_not_pinned():
    # a state seen a handful of times has a wide bootstrap bound even when its point estimate is small
    c = runs_with_blind_state(n_runs=30)
    c[:, :, 2] = 0
    c[0, 0, 2, 2] = 1
    c[1, 1, 2, 2] = 1
    ev = action_evidence(c, seed=0, n_boot=200)
    assert 2 not in ev.blind_spots(0.05)


def test_bootstrap_is_deterministic_and_file_round_trips(tmp_path):
    counts = runs_with_blind_state()
    a = action_evidence(counts, seed=np.random.SeedSequence(5), n_boot=50, case=None)
    b = action_evidence(counts, seed=np.random.SeedSequence(5), n_boot=50, case=None)
    np.testing.assert_array_equal(a.upper, b.upper)
    path = tmp_path / "evidence.json"
    a.save(path)
    back = ActionEvidence.load(path)
    np.testing.assert_allclose(back.upper, a.upper, atol=1e-6)
    assert back.blind_spots(0.05) == a.blind_spots(0.05)


def test_evidence_file_errors(tmp_path):
    with pytest.raises(SwarmkitError, match="does not exist"):
        ActionEvidence.load(tmp_path / "nope.json")
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"format": "something else"}))
    with pytest.raises(SwarmkitError, match="not an action-evidence file"):
        ActionEvidence.load(bad)
    ev = action_evidence(runs_with_blind_state(), seed=0, n_boot=5, case=None)
    good = tmp_path / "ev.json"
    ev.save(good)
    with pytest.raises(SwarmkitError, match="is for case None, expected 'B1'"):
        ActionEvidence.load(good, case="B1")
    with pytest.raises(SwarmkitError, match="delta"):
        ev.blind_spots(1.5)


# ---------------------------------------------------------------------- pinning in the optimiser
def model_with_blind_state() -> TransitionModel:
    return TransitionModel().fit(runs_with_blind_state())


@pytest.mark.parametrize("method", ["ga", "exact"])
def test_pinned_rows_equal_the_training_policy(method):
    model = model_with_blind_state()
    res = optimize_policy(model, [2], seed=3, generations=20, method=method, pinned=[0], progress=False)
    np.testing.assert_array_equal(res.policy[0], mean_random_policy(3, 3)[0])
    assert res.blind_spots == [0]
    assert res.summary()["blind_spots"] == [0]


def test_pinned_genes_never_change_in_the_ga(monkeypatch):
    """Every genome the GA evaluates carries the training policy's values in the pinned rows."""
    model = model_with_blind_state()
    seen: list[np.ndarray] = []
    original = ga.offspring

    def spy(pop):
        seen.append(np.array(pop, dtype=np.float64))
        return original(pop)

    monkeypatch.setattr(ga, "offspring", spy)
    optimize_policy(model, [2], seed=4, generations=15, pinned=[0], method="ga", progress=False)
    assert len(seen) == 15
    for pop in seen:  # populations after evaluation: pinned genes reset to 1/M
        np.testing.assert_array_equal(pop[:, 0:3], 1.0 / 3)
