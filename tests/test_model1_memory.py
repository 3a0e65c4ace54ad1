"""Model 1 with memory (swarmkit.model1.memory, MicroMacroModel(architecture="memory")): the moving averages,
what a held distribution means, learning a fitness that depends on the past, persistence and the S_des
search."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from swarmkit.data.runs import RunSet
from swarmkit.data.samples import RunSamples
from swarmkit.desired.search import desired_states
from swarmkit.errors import SwarmkitError
from swarmkit.model1.ensemble import fit_ensemble
from swarmkit.model1.estimator import MicroMacroModel
from swarmkit.model1.memory import MEMORY_TIMESCALES, check_timescales, held, memory_inputs

N = 5
GOOD = 3  # the state whose slow average is the fitness


def _run(rng: np.random.Generator, run_id: int, n: int = 240, dt: float = 0.5) -> RunSamples:
    """A run whose F_g is a slow average: F_g(t) = 10 (m(t) − 1/N), m the one-minute exponential average of
    the occupancy of state GOOD (m(0) = P_GOOD(0); m(t_i) = m(t_{i-1}) + (1 − e^(-dt/60)) (P_GOOD(t_i) −
    m(t_{i-1}))). P_s changes every sample, F_g slowly: at any instant F_g depends on the past, not on
    P_s(t), so a feed-forward network cannot follow it."""
    logits = rng.normal(0.0, 1.5, size=(n, N))
    p = np.exp(logits - logits.max(axis=1, keepdims=True))
    p /= p.sum(axis=1, keepdims=True)
    m = np.empty(n)
    m[0] = p[0, GOOD]
    for i in range(1, n):
        m[i] = m[i - 1] + (1 - np.exp(-dt / 60.0)) * (p[i, GOOD] - m[i - 1])
    return RunSamples(run_id, np.arange(n) * dt, p, 10.0 * (m - 1.0 / N))


@pytest.fixture(scope="module")
def slow_average():
    rng = np.random.default_rng(3)
    return (
        RunSet(name="train", runs=tuple(_run(rng, i) for i in range(40))),
        RunSet(name="vs", runs=tuple(_run(rng, 100 + i) for i in range(20))),
    )


def _model(architecture: str, seed: int = 0) -> MicroMacroModel:
    return MicroMacroModel(N, hidden=16, lr=3e-3, epochs=10, seed=seed, architecture=architecture)


@pytest.fixture(scope="module")
def memory_model(slow_average):
    return _model("memory").fit(slow_average[0])


# ------------------------------------------------------------------ the moving averages
def test_averages_start_at_the_first_sample_and_follow_the_recurrence():
    rng = np.random.default_rng(0)
    p = rng.dirichlet(np.ones(N), size=30)
    t = np.cumsum(rng.uniform(0.1, 2.0, size=30))
    x = memory_inputs(p, t, (5.0, 50.0))
    assert x.shape == (30, 3 * N) and x.dtype == np.float32
    np.testing.assert_allclose(x[:, :N], p, rtol=1e-6)
    m = p[0].copy()
    for i in range(1, 30):
        m = m + (1 - np.exp(-(t[i] - t[i - 1]) / 50.0)) * (p[i] - m)
    np.testing.assert_allclose(x[-1, 2 * N :], m, rtol=1e-5)
    np.testing.assert_allclose(x[:, N:].reshape(30, 2, N).sum(axis=2), 1.0, atol=1e-5)  # still distributions


@settings(max_examples=40, deadline=None)
@given(st.floats(0.05, 5.0), st.floats(1.0, 300.0), st.integers(0, 2**31 - 1))
def test_one_long_step_equals_two_short_ones_under_a_held_input(dt, tau, seed):
    """Irregular sampling is exact: holding P for 2 dt moves an average as two steps of dt do."""
    rng = np.random.default_rng(seed)
    a, b = rng.dirichlet(np.ones(N)), rng.dirichlet(np.ones(N))
    two = memory_inputs(np.stack([a, b, b]), np.array([0.0, dt, 2 * dt]), (tau,))
    one = memory_inputs(np.stack([a, b]), np.array([0.0, 2 * dt]), (tau,))
    np.testing.assert_allclose(two[-1], one[-1], rtol=1e-5, atol=1e-7)


def test_a_held_distribution_is_what_a_run_that_held_it_gives():
    p = np.random.default_rng(1).dirichlet(np.ones(N))
    run = memory_inputs(np.tile(p, (50, 1)), np.arange(50.0), MEMORY_TIMESCALES)
    np.testing.assert_allclose(held(p[None], len(MEMORY_TIMESCALES))[0], run[-1], rtol=1e-6)


def test_bad_time_scales_and_times_are_refused():
    for bad in ((), (0.0,), (60.0, 15.0), (15.0, 15.0), (float("nan"),)):
        with pytest.raises(SwarmkitError, match="time-scales"):
            check_timescales(bad)
    with pytest.raises(SwarmkitError, match="decrease"):
        memory_inputs(np.full((3, N), 1 / N), np.array([0.0, 2.0, 1.0]), (5.0,))
    with pytest.raises(SwarmkitError, match="do not match"):
        memory_inputs(np.full((3, N), 1 / N), np.array([0.0, 1.0]), (5.0,))


# ------------------------------------------------------------------ the estimator
def test_memory_follows_a_slow_average_that_the_feedforward_network_cannot(slow_average, memory_model):
    train, vs = slow_average
    ff = _model("feedforward").fit(train)
    mem = memory_model
    assert mem.n_inputs == N * (1 + len(MEMORY_TIMESCALES)) and ff.n_inputs == N
    r_ff, r_mem = ff.score(vs), mem.score(vs)
    assert r_mem > 0.8 and r_mem > r_ff + 0.2, (r_ff, r_mem)
    # judged on each run's own history: predict_run, not the held prediction of predict
    run = vs.runs[0]
    assert not np.allclose(mem.predict_run(run), mem.predict(run.P_s))


def test_predict_is_the_prediction_for_a_held_distribution(memory_model):
    mem = memory_model
    p = np.random.default_rng(2).dirichlet(np.ones(N))
    long_run = RunSamples(0, np.arange(4000) * 0.5, np.tile(p, (4000, 1)), np.zeros(4000))
    assert mem.predict(p[None])[0] == pytest.approx(mem.predict_run(long_run)[-1], rel=1e-5, abs=1e-5)


def test_memory_model_round_trip_and_old_sidecars_are_feedforward(tmp_path, slow_average, memory_model):
    import json

    train, vs = slow_average
    mem = memory_model
    path, side = mem.save(tmp_path / "m.pt")
    doc = json.loads(side.read_text())
    assert doc["architecture"]["type"] == "mlp-relu-memory"
    assert doc["architecture"]["n_inputs"] == N * 4
    assert doc["architecture"]["memory_timescales_s"] == list(MEMORY_TIMESCALES)
    back = MicroMacroModel.load(path)
    assert back.architecture == "memory"
    np.testing.assert_array_equal(back.predict_run(vs.runs[1]), mem.predict_run(vs.runs[1]))
    # a sidecar written before the architecture existed holds a feed-forward network
    ff = MicroMacroModel(N, hidden=4, lr=1e-3, epochs=1).fit(RunSet(name="t", runs=train.runs[:2]))
    p2, s2 = ff.save(tmp_path / "f.pt")
    old = json.loads(s2.read_text())
    del old["hyperparameters"]["architecture"]
    s2.write_text(json.dumps(old))
    assert MicroMacroModel.load(p2).architecture == "feedforward"


def test_memory_needs_whole_runs_and_a_known_architecture():
    mem = _model("memory")
    with pytest.raises(SwarmkitError, match="sample times"):
        mem.partial_fit([(np.full((4, N), 1 / N), np.zeros(4))])
    with pytest.raises(SwarmkitError, match="architecture"):
        MicroMacroModel(N, hidden=4, lr=1e-3, architecture="recurrent")


def test_members_trained_together_equal_one_at_a_time(slow_average):
    train, _ = slow_average
    small = RunSet(name="train", runs=train.runs[:6])
    together = fit_ensemble([_model("memory", seed=s) for s in (1, 2)], small)
    alone = [_model("memory", seed=s).fit(small) for s in (1, 2)]
    x = np.random.default_rng(5).dirichlet(np.ones(N), size=16)
    for a, b in zip(together, alone, strict=True):
        np.testing.assert_allclose(a.predict(x), b.predict(x), rtol=1e-4, atol=1e-4)


def test_sdes_of_a_memory_model_asks_for_held_distributions(memory_model):
    mem = memory_model
    ref = np.full(N, 1 / N)
    got = desired_states(mem, np.arange(N), query="mixture", reference=ref)
    assert GOOD in got.desired  # the only state that raises F_g
    # the search scores a set by the model's answer for a swarm that holds the mixture
    x = np.zeros((1, N), np.float32)
    x[0, list(got.desired)] = 1.0
    n = len(got.observed)
    mix = (1 - x.sum() / n) * ref[None] + x / n
    assert got.predicted_fitness == pytest.approx(mem.predict(mix)[0], rel=1e-5)


def test_the_fig5_prediction_of_a_memory_model_follows_the_run(memory_model, slow_average):
    from swarmkit.model1.estimator import sample_prediction

    _, vs = slow_average
    df = sample_prediction(memory_model, vs, run_id=vs.runs[2].run_id)
    np.testing.assert_allclose(df["F_pred"], memory_model.predict_run(vs.runs[2]))
    r = np.corrcoef(df["F_pred"], df["F_true"])[0, 1]
    assert df["pearson"].iloc[0] == pytest.approx(r, abs=1e-6) and r > 0.8
