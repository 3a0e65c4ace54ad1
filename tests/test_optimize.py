"""The PageRank GA: reproducible per seed, isolated from the caller's random state, improving, ε-bounded."""

from __future__ import annotations

import random

import numpy as np
import pytest

from swarmkit.errors import SwarmkitError
from swarmkit.model2.estimator import TransitionModel
from swarmkit.optimize.optimizer import optimize_policy
from swarmkit.optimize.pagerank import fpr


def chain_model(n_actions: int) -> TransitionModel:
    """A 6-state chain where action 0 moves up (towards the desired states 4, 5) and the others move down.

    The environment pushes robots down, so the optimum clearly differs from the training (mean random)
    policy: always take action 0 (M > 1), or always act (M = 1) below the desired states.
    """
    n = 6
    c = np.zeros((n_actions + 1, n, n), dtype=np.int64)
    for s in range(n):
        c[0, s, min(s + 1, n - 1)] += 10
        c[0, s, s] += 2
        for k in range(1, n_actions):
            c[k, s, max(s - 1, 0)] += 10
        c[n_actions, s, max(s - 1, 0)] += 6
        c[n_actions, s, s] += 6
    return TransitionModel().fit(c)


DESIRED = [4, 5]


@pytest.mark.parametrize("m", [1, 3])
def test_reproducible_per_seed_and_isolated(m):
    model = chain_model(m)
    random.seed(123)
    before = random.getstate()
    a = optimize_policy(model, DESIRED, seed=7, generations=30, method="ga", progress=False)
    assert random.getstate() == before  # the caller's random state is restored
    random.seed(999)  # a different caller state does not change the result
    b = optimize_policy(model, DESIRED, seed=7, generations=30, method="ga", progress=False)
    np.testing.assert_array_equal(a.policy, b.policy)
    assert a.logbook == b.logbook
    c = optimize_policy(model, DESIRED, seed=8, generations=30, method="ga", progress=False)
    assert not np.array_equal(a.policy, c.policy)


@pytest.mark.parametrize("m", [1, 3])
def test_improves_over_initial_population_and_training_policy(m):
    model = chain_model(m)
    res = optimize_policy(model, DESIRED, seed=0, generations=60, method="ga", progress=False)
    log = res.logbook
    assert [r["gen"] for r in log] == list(range(61))
    assert all(r["nevals"] == 20 for r in log)
    assert res.fitness > log[0]["max"]  # better than anything in the random initial population
    assert res.fitness > res.initial_fitness
    # hall of fame: the returned policy is the best ever evaluated, not just the final population's best
    assert res.fitness == pytest.approx(max(r["max"] for r in log))
    assert res.fitness == pytest.approx(fpr(res.policy, model, DESIRED))
    if m > 1:
        np.testing.assert_allclose(res.policy.sum(axis=1), 1.0)
        # below the desired states the optimum is to move up (action 0)
        assert (res.policy[:4, 0] > 0.5).all()
    else:
        assert (res.policy[:4, 0] > 0.5).all()


@pytest.mark.parametrize(("m", "eps"), [(1, 0.05), (1, 0.3), (3, 0.05), (3, 1 / 3)])
def test_epsilon_lower_bound_respected(m, eps):
    model = chain_model(m)
    res = optimize_policy(model, DESIRED, seed=1, generations=40, epsilon=eps, method="ga", progress=False)
    assert res.policy.min() >= eps - 1e-12
    if m > 1:
        np.testing.assert_allclose(res.policy.sum(axis=1), 1.0)
    else:
        assert res.policy.max() <= 1.0
    # the bound costs fitness compared with the unbounded optimum of the same run length
    free = optimize_policy(model, DESIRED, seed=1, generations=40, method="ga", progress=False)
    assert free.fitness >= res.fitness - 1e-9


def test_epsilon_out_of_range_rejected():
    with pytest.raises(SwarmkitError, match="epsilon"):
        optimize_policy(
            chain_model(3), DESIRED, seed=0, generations=1, epsilon=0.5, method="ga", progress=False
        )
    with pytest.raises(SwarmkitError, match="epsilon"):
        optimize_policy(
            chain_model(1), DESIRED, seed=0, generations=1, epsilon=-0.1, method="ga", progress=False
        )


def test_states_without_information_keep_training_policy():
    c = np.zeros((2, 4, 4), dtype=np.int64)
    c[0, 0, 1] = c[0, 1, 2] = c[0, 2, 0] = c[1, 1, 0] = c[1, 2, 1] = 5
    model = TransitionModel().fit(c)  # state 3 never occurs
    res = optimize_policy(model, [2, 3], seed=0, generations=10, method="ga", progress=False)
    assert res.unobserved == [3] and res.dropped_desired == [3] and res.desired == [2]
    assert res.policy[3, 0] == 0.5


def test_empty_desired_rejected():
    with pytest.raises(SwarmkitError, match="empty"):
        optimize_policy(chain_model(1), [], seed=0, generations=1, method="ga", progress=False)


def test_bad_seed_rejected():
    with pytest.raises(SwarmkitError, match="seed"):
        optimize_policy(chain_model(1), DESIRED, seed=-1, generations=1, method="ga", progress=False)
