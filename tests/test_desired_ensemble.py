"""S_des over K Model 1 networks (swarmkit.model1.ensemble, swarmkit.desired.ensemble) and its CLI steps
(``train-model1-members``, ``desired-states --members``)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from test_model1 import count_runs, fast_model, planted_counts, planted_runs, write_dataset

from swarmkit.cli import main
from swarmkit.data.runs import load_runs
from swarmkit.desired.ensemble import (
    EnsembleMean,
    confident_states,
    desired_states_ensemble,
    state_effects,
    t_quantile,
)
from swarmkit.desired.search import desired_states, mean_distribution, observed_states
from swarmkit.errors import SwarmkitError
from swarmkit.model1.ensemble import fit_ensemble
from swarmkit.model1.estimator import MicroMacroModel
from swarmkit.steps.model1 import model1_seed

WEIGHTS = np.array([3.0, -3.0, 2.0, -2.0, 4.0, -4.0])  # additive F: states 0, 2, 4 good, 1, 3, 5 bad


def additive_runs(n_runs: int, seed: int):
    """Runs whose F_g is an additive function of P_s with clearly signed state effects (WEIGHTS)."""
    rng = np.random.default_rng(seed)
    runs = []
    for r in range(n_runs):
        counts = planted_counts(rng, 6, 40, int(rng.integers(5, 31)))
        p = counts / counts.sum(axis=1, keepdims=True)
        runs.append((r, 0.5 * np.arange(1, 41), p, p @ WEIGHTS + rng.normal(0.0, 0.1, 40)))
    return runs


@pytest.fixture(scope="module")
def additive_ensemble():
    train = additive_runs(40, seed=3)
    models = fit_ensemble([fast_model(6, seed=s, epochs=5) for s in (0, 1000, 2000, 3000)], train)
    return models, train


def test_batched_training_equals_one_network_at_a_time():
    train, val = planted_runs(20, seed=1), planted_runs(6, seed=2)
    alone = [fast_model(seed=s).fit(train, None) for s in (0, 7)]
    together = fit_ensemble([fast_model(seed=s) for s in (0, 7)], train, {"vs1": val})
    x = np.random.default_rng(0).dirichlet(np.ones(8), 50)
    for a, b in zip(alone, together, strict=True):
        for pa, pb in zip(a.net_.parameters(), b.net_.parameters(), strict=True):
            assert (pa - pb).abs().max().item() < 1e-5  # float32 rounding of bmm vs mm only
        assert np.abs(a.predict(x) - b.predict(x)).max() < 1e-4
        assert b.n_steps_ == a.n_steps_ and b.runs_seen_ == a.runs_seen_
        assert b.target_mean_ == a.target_mean_ and b.target_std_ == a.target_std_
        assert set(b.metrics_) == {"vs1"} and b.metrics_["vs1"]["n_runs"] == 6
    # Different seeds give different networks.
    assert np.abs(together[0].predict(x) - together[1].predict(x)).max() > 1e-3


def test_fit_ensemble_refuses_mixed_recipes_and_repeated_seeds():
    train = planted_runs(2, seed=1)
    with pytest.raises(SwarmkitError, match="differ in lr"):
        fit_ensemble([fast_model(seed=0), fast_model(seed=1, lr=1e-4)], train)
    with pytest.raises(SwarmkitError, match="must be distinct"):
        fit_ensemble([fast_model(seed=0), fast_model(seed=0)], train)
    with pytest.raises(SwarmkitError, match="tied"):
        fit_ensemble([fast_model(seed=0, tied_hidden=True), fast_model(seed=1, tied_hidden=True)], train)
    with pytest.raises(SwarmkitError, match="no models"):
        fit_ensemble([], train)


def test_member_seeds_extend_model1s_own_seed():
    seeds = [model1_seed(2020, "C", k) for k in range(15)]
    assert seeds[0] == model1_seed(2020, "C")  # member 0 is the workflow's Model 1
    assert len(set(seeds)) == 15 and all(0 <= s < 2**63 for s in seeds)
    assert model1_seed(2020, "A", 1) != model1_seed(2020, "C", 1) != model1_seed(2021, "C", 1)
    with pytest.raises(SwarmkitError, match=">= 0"):
        model1_seed(2020, "C", -1)


def test_stacked_gradient_equals_each_networks_own():
    import torch

    nets = [fast_model(seed=s)._build() for s in (0, 1, 2)]
    gen = torch.Generator().manual_seed(0)
    x, y = torch.rand(3, 16, 8, generator=gen), torch.rand(3, 16, generator=gen)
    groups = list(zip(*(n._linears() for n in nets), strict=True))
    weights = [torch.stack([lin.weight for lin in g]).detach().clone() for g in groups]
    biases = [torch.stack([lin.bias for lin in g]).detach().clone() for g in groups]
    from swarmkit.model1.network import stacked_mse_grad_

    stacked_mse_grad_(weights, biases, x, y)
    for k, net in enumerate(nets):
        net.mse_grad_(x[k], y[k])
        for lin, w, b in zip(net._linears(), weights, biases, strict=True):
            assert torch.allclose(lin.weight.grad, w.grad[k], atol=1e-6)
            assert torch.allclose(lin.bias.grad, b.grad[k], atol=1e-6)


def test_t_quantile_matches_scipy():
    stats = pytest.importorskip("scipy.stats")
    for level in (0.6, 0.8, 0.9, 0.95, 0.99):
        for df in (1, 2, 4, 9, 30):
            assert t_quantile(level, df) == pytest.approx(stats.t.ppf(level, df), abs=1e-5)
    with pytest.raises(SwarmkitError, match=r"\[0.5, 1\)"):
        t_quantile(1.0, 3)
    with pytest.raises(SwarmkitError, match="at least 2"):
        t_quantile(0.9, 0)


def test_confident_states_keeps_agreed_positives_only():
    rng = np.random.default_rng(0)
    k = 5
    clear = np.tile([1.0, -1.0, 0.8], (k, 1)) + rng.normal(0, 0.05, (k, 3))
    noisy = np.array([[0.3], [-0.3], [0.2], [-0.25], [0.1]])  # sign follows the member
    effects = np.hstack([clear, noisy])
    keep, t = confident_states(effects, 0.9)
    assert keep.tolist() == [True, False, True, False]
    assert t[0] > t_quantile(0.9, k - 1) > abs(t[3])
    # Only each network's sign pattern counts: rescaling a member changes nothing.
    scaled = effects * np.array([[10.0], [1.0], [0.1], [3.0], [1.0]])
    assert confident_states(scaled, 0.9)[0].tolist() == keep.tolist()
    with pytest.raises(SwarmkitError, match="K >= 2"):
        confident_states(effects[:1], 0.9)
    with pytest.raises(SwarmkitError, match="same effect"):
        confident_states(np.vstack([effects[0], np.zeros(4)]), 0.9)


def test_state_effects_are_the_one_state_mixture_queries(additive_ensemble):
    models, train = additive_ensemble
    obs = observed_states(train)
    ref = mean_distribution(train)
    e = state_effects(models[0], obs, ref)
    x = (1 - 1 / 6) * ref + np.eye(6)[2] / 6
    assert e[2] == pytest.approx(models[0].predict(x)[0] - models[0].predict(ref)[0], rel=1e-5)
    assert (np.sign(e) == np.sign(WEIGHTS - ref @ WEIGHTS)).all()


def test_ensemble_finds_the_positive_states_and_records_its_evidence(additive_ensemble):
    models, train = additive_ensemble
    obs, ref = observed_states(train), mean_distribution(train)
    res = desired_states_ensemble(models, obs, reference=ref, level=0.9, resolve="confidence")
    assert res.desired == (0, 2, 4) and res.query == "mixture"
    conf = res.confidence
    assert conf["members"] == [0, 1000, 2000, 3000] and conf["confident"] == [0, 2, 4]
    assert len(conf["effects"]) == 4 and len(conf["t"]) == 6 and conf["level"] == 0.9
    assert res.observed == tuple(range(6)) and "confidence" in res.to_dict()
    # The search ran on the mean of the members' predictions.
    mean = EnsembleMean(models)
    x = (1 - 3 / 6) * ref + np.isin(np.arange(6), [0, 2, 4]) / 6
    assert res.predicted_fitness == pytest.approx(np.mean([m.predict(x)[0] for m in models]), rel=1e-5)
    assert mean.n_states == 6
    # The default rule (the mean network's best set) and the tie rule: clearly ahead of every other set.
    for rule in ("mean", "tie"):
        tie = desired_states_ensemble(models, obs, reference=ref, level=0.9, resolve=rule)
        assert tie.desired == (0, 2, 4) and tie.tie["resolved"] == "clear winner" and "tie" in tie.to_dict()
    # One member: exactly the one-network mixture query.
    one = desired_states_ensemble(models[:1], obs, reference=ref, level=0.9)
    assert one.top == desired_states(models[0], obs, query="mixture", reference=ref).top
    assert one.confidence == {} and one.tie == {}


def test_ensemble_refuses_an_empty_answer_and_mixed_members(additive_ensemble):
    models, train = additive_ensemble
    obs, ref = observed_states(train), mean_distribution(train)
    with pytest.raises(SwarmkitError, match="no state has a positive effect"):
        desired_states_ensemble(models, obs[[1, 3, 5]], reference=ref, level=0.9, resolve="confidence")
    other = fast_model(8, seed=5).fit(planted_runs(2, seed=1), None)
    with pytest.raises(SwarmkitError, match="disagree"):
        EnsembleMean([models[0], other])


def test_cli_members_then_desired_states(tmp_path, capsys):
    train_dir = tmp_path / "train"
    write_dataset(train_dir, "A", count_runs(6, n_states=8, seed=5, observed=range(6)))
    runs = load_runs(train_dir)
    model = MicroMacroModel.for_case("A", seed=model1_seed(3, "A"), epochs=1, keep_snapshots=False)
    pt, _ = model.fit(runs).save(tmp_path / "model1.pt")
    members = tmp_path / "members"
    argv = ["train-model1-members", "--train", str(train_dir), "--out-dir", str(members)]
    assert main([*argv, "--members", "3", "--seed", "3", "--epochs", "1"]) == 0
    paths = sorted(members.glob("member*.pt"))
    assert [p.name for p in paths] == ["member1.pt", "member2.pt"]
    loaded = [MicroMacroModel.load(p) for p in paths]
    assert [m.seed for m in loaded] == [model1_seed(3, "A", 1), model1_seed(3, "A", 2)]
    # The files hold exactly what the library trains for those seeds.
    again = fit_ensemble(
        [MicroMacroModel.for_case("A", seed=m.seed, epochs=1, keep_snapshots=False) for m in loaded], runs
    )
    x = mean_distribution(runs)[None, :]
    assert [float(m.predict(x)[0]) for m in loaded] == [float(m.predict(x)[0]) for m in again]

    out = tmp_path / "desired.json"
    base = ["desired-states", "--model", str(pt), "--train", str(train_dir), "--out", str(out)]
    assert main([*base, "--query", "mixture", "--confidence", "0.5", "--members", *map(str, paths)]) == 0
    data = json.loads(out.read_text())
    expected = desired_states_ensemble(
        [MicroMacroModel.load(pt), *loaded],
        observed_states(runs),
        reference=mean_distribution(runs),
        level=0.5,
    )
    assert data["desired"] == list(expected.desired) and data["members"] == list(map(str, paths))
    assert data["confidence"]["members"] == [model1_seed(3, "A", k) for k in range(3)]
    assert data["desired"] == data["tie"]["desired"] == data["top"][0]["states"]
    assert data["tie"]["sets"][0]["states"] == data["desired"]  # the default: the mean network's best
    assert "confident over 3 networks" in capsys.readouterr().out
    # Bad input: a clear error, and the earlier output is not touched.
    before = out.read_text()
    assert main([*base, "--query", "binary", "--members", str(paths[0])]) == 2
    assert "--members needs --query mixture" in capsys.readouterr().err
    assert main([*base, "--query", "mixture", "--members", str(pt)]) == 2
    assert "repeat" in capsys.readouterr().err
    assert main([*base, "--query", "mixture", "--confidence", "1.0", "--members", str(paths[0])]) == 2
    assert "[0.5, 1)" in capsys.readouterr().err
    assert out.read_text() == before
    assert main([*argv, "--members", "1"]) == 2
    assert "nothing to train" in capsys.readouterr().err
