"""The S_des tie rule (swarmkit.desired.ensemble, ``resolve="tie"``) on synthetic Model 1 networks.

Each member is a linear network ``F(x) = x · w_k`` with ``w_k = w + noise``: the mixture score of a set is
then exactly additive in its states' effects, and a state whose true effect is about 0 is in or out of one
network's (and of the mean network's) best set by the luck of its noise: a planted near-tie. The rule must
give the same S_des whatever the members' noise (reseeded) and order (permuted), and keep a clear winner.
"""

from __future__ import annotations

import numpy as np
import pytest

from swarmkit.desired.ensemble import desired_states_ensemble, member_scores, near_ties

N = 8
#: States 0-2 clearly good, 3-4 about neutral (the near-tie), 5-7 clearly bad.
W = np.array([3.0, 2.5, 2.0, 0.01, -0.01, -2.0, -2.5, -3.0])
REF = np.full(N, 1.0 / N)
OBS = np.arange(N)


class Linear:
    """A stand-in for a fitted Model 1 network: ``F(x) = x · w`` (what the S_des search calls)."""

    def __init__(self, w: np.ndarray, seed: int) -> None:
        self.w, self.seed = np.asarray(w, dtype=np.float64), seed
        self.case, self.n_states, self.threads = None, N, 1

    def __is_fitted__(self) -> bool:
        return True

    def _forward_states(self, x: np.ndarray) -> np.ndarray:
        return np.asarray(x, dtype=np.float64) @ self.w


def members(seed: int, k: int = 5, noise: float = 0.3) -> list[Linear]:
    rng = np.random.default_rng(seed)
    return [Linear(W + rng.normal(0.0, noise, N) * (np.abs(W) < 0.5), seed * 100 + i) for i in range(k)]


def test_a_planted_near_tie_resolves_the_same_whatever_the_members_seeds_and_order():
    tie, mean = set(), set()
    for seed in range(12):
        ms = members(seed)
        res = desired_states_ensemble(ms, OBS, reference=REF, level=0.9, resolve="tie")
        again = desired_states_ensemble(ms[::-1], OBS, reference=REF, level=0.9, resolve="tie")
        assert again.desired == res.desired  # the members' order does not matter
        tie.add(res.desired)
        mean.add(desired_states_ensemble(ms, OBS, reference=REF, level=0.9, resolve="mean").desired)
        record = res.tie
        if len(record["sets"]) > 1:
            assert set(record["differing"]) <= {3, 4} and record["resolved"].startswith("the states every")
            assert record["sets"][0]["below_best"] == 0.0
            assert all(s["below_best"] <= 1.6 * s["se"] + 1e-12 for s in record["sets"])  # t_{0.9,4} = 1.53
    assert tie == {(0, 1, 2)}
    assert len(mean) > 1  # the mean network alone is the seed lottery the rule ends


def test_a_clear_winner_is_untouched():
    ms = members(0, noise=0.0)
    clear = np.array([3.0, 2.5, 2.0, 1.0, -1.0, -2.0, -2.5, -3.0])
    for i, m in enumerate(ms):  # clearly signed effects, a little noise on every state
        m.w = clear + np.random.default_rng(i).normal(0.0, 0.05, N)
    res = desired_states_ensemble(ms, OBS, reference=REF, level=0.9, resolve="tie")
    mean = desired_states_ensemble(ms, OBS, reference=REF, level=0.9, resolve="mean")
    assert res.desired == mean.desired == (0, 1, 2, 3)
    assert res.tie["resolved"] == "clear winner" and len(res.tie["sets"]) == 1
    assert res.predicted_fitness == mean.predicted_fitness and res.top == mean.top


def test_near_ties_is_a_one_sided_t_bound_on_the_members_differences():
    scores = np.array([[1.0, 0.99, 0.5], [1.0, 1.01, 0.4], [1.0, 1.0, 0.6]])
    tied, gap, se = near_ties(scores, 0.9)
    assert tied.tolist() == [True, True, False]
    assert gap[1] == pytest.approx(0.0) and gap[2] == pytest.approx(0.5)
    assert se[2] == pytest.approx(np.std([0.5, 0.6, 0.4], ddof=1) / np.sqrt(3))
    one, _, _ = near_ties(scores[:1], 0.9)
    assert one.tolist() == [True, False, False]  # one network: no spread, nothing tied
    # The members' scores are their mixture queries.
    ms = members(1, k=2)
    s = member_scores(ms, [(0,), (0, 1)], OBS, REF)
    x = (1 - 1 / N) * REF + np.eye(N)[0] / N
    assert s[:, 0] == pytest.approx([x @ m.w for m in ms])


def test_suite_desired_seeds_are_ensembles_of_per_seed_networks(tmp_path, capsys):
    """``swarmkit suite-desired --per-seed K``: seed g is the ensemble of networks gK..gK+K-1, written as
    ``desired-states --model <first> --members <others>`` writes it, near-tie record included."""
    import json

    from test_model1 import count_runs, write_dataset

    from swarmkit.cli import main
    from swarmkit.data.runs import load_runs
    from swarmkit.model1.ensemble import fit_ensemble
    from swarmkit.model1.estimator import MicroMacroModel
    from swarmkit.steps.model1 import model1_seed

    train = tmp_path / "train"
    write_dataset(train, "A", count_runs(6, n_states=8, seed=5, observed=range(6)))
    runs = load_runs(train)
    nets = [MicroMacroModel.for_case("A", seed=model1_seed(3, "A", k), epochs=1) for k in range(4)]
    paths = [str(m.save(tmp_path / f"net{k}.pt")[0]) for k, m in enumerate(fit_ensemble(nets, runs))]
    out = tmp_path / "suite"
    settings = ["--query", "mixture", "--confidence", "0.9", "--train", str(train)]
    assert (
        main(["suite-desired", "--models", *paths, "--per-seed", "2", *settings, "--out-dir", str(out)]) == 0
    )
    assert "2 seeds of 2 networks" in capsys.readouterr().out
    for g in range(2):
        one = tmp_path / f"one{g}.json"
        argv = ["desired-states", "--model", paths[2 * g], "--members", paths[2 * g + 1], "--out", str(one)]
        assert main([*argv, *settings]) == 0
        seed = json.loads((out / f"desired_seed{g}.json").read_text())
        alone = json.loads(one.read_text())
        assert seed["desired"] == alone["desired"] and seed["tie"] == alone["tie"]
        assert (
            seed["tie"]["resolved"] and seed["top"][0]["states"] == seed["desired"] == seed["tie"]["desired"]
        )
    assert not (out / "desired_seed2.json").exists()
    capsys.readouterr()
    assert (
        main(["suite-desired", "--models", *paths, "--per-seed", "3", *settings, "--out-dir", str(out)]) == 2
    )
    assert "divides the number of networks" in capsys.readouterr().err


def test_the_members_scores_are_the_searchs_under_every_rule():
    """The near-tie's scores are the members' own mixture scores of the sets the search ranked: their mean
    is the search's predicted F_g, whether it searched every state or the confident ones only."""
    ms = members(3)
    for rule in ("mean", "tie", "confidence"):
        res = desired_states_ensemble(ms, OBS, reference=REF, level=0.9, resolve=rule)
        sets = [s for s, _ in res.top]
        mean = member_scores(ms, sets, OBS, REF).mean(axis=0)
        assert mean == pytest.approx([f for _, f in res.top], rel=1e-6)
        assert res.tie["sets"][0]["predicted_fitness"] == pytest.approx(max(f for _, f in res.top), rel=1e-6)
