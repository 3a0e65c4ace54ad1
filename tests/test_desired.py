"""Desired states (swarmkit.desired.search): exhaustive search, DEAP GA, observed states, the CLI step."""

from __future__ import annotations

import copy
import json
import random

import numpy as np
import pytest
import torch
from test_model1 import PLANTED, count_runs, fast_model, planted_runs, write_dataset

from swarmkit import seeding
from swarmkit.cli import main
from swarmkit.data.runs import RunSet
from swarmkit.desired.search import DesiredStates, desired_states, observed_states
from swarmkit.errors import SwarmkitError
from swarmkit.model1.estimator import MicroMacroModel

OBSERVED = (0, 1, 2, 3, 4, 5)  # states 6 and 7 never occur in the training data


@pytest.fixture(scope="module")
def planted_model():
    """A small Model 1 trained on the planted F (S* = {1, 3, 4}); states 6 and 7 never occur."""
    train = planted_runs(60, seed=11, observed=OBSERVED, subsets=True)
    model = fast_model(epochs=10, hidden=32, lr=3e-3).fit(train)
    model.case = "A"
    return model, train


def test_observed_states(planted_model):
    _, train = planted_model
    assert observed_states(train).tolist() == list(OBSERVED)
    with pytest.raises(SwarmkitError, match="no runs"):
        observed_states([])


def test_exhaustive_finds_planted_set(planted_model):
    model, train = planted_model
    res = desired_states(model, observed_states(train), method="exhaustive", top=5)
    assert res.desired == PLANTED
    assert res.method == "exhaustive" and res.query == "fractions"
    assert res.n_evaluated == 2 ** len(OBSERVED) - 1
    assert res.unobserved == (6, 7) and res.observed == OBSERVED
    assert res.labels == ("1 neighbour", "3 neighbours", "4 neighbours")
    # top is sorted best first, its head is the answer, and each entry's score is the model's prediction.
    assert [s for s, _ in res.top][0] == PLANTED and len(res.top) == 5
    scores = [f for _, f in res.top]
    assert scores == sorted(scores, reverse=True)
    for states, f in res.top:
        x = np.zeros(8)
        x[list(states)] = 1.0 / len(states)
        assert model.predict(x)[0] == pytest.approx(f, rel=1e-6)


def test_auto_is_exhaustive_for_small_n(planted_model):
    model, train = planted_model
    assert desired_states(model, observed_states(train)).method == "exhaustive"


def test_ga_agrees_with_exhaustive_and_restores_random_state(planted_model):
    model, train = planted_model
    random.seed(2024)
    state = random.getstate()
    res = desired_states(model, observed_states(train), method="ga", seed=3, ga_settings={"generations": 40})
    assert random.getstate() == state
    assert res.method == "ga" and res.desired == PLANTED
    assert res.ga_settings["population"] == 100 and res.ga_settings["mut_indpb"] == 0.05
    again = desired_states(
        model, observed_states(train), method="ga", seed=3, ga_settings={"generations": 40}
    )
    assert again.top == res.top  # seeded: same answer, same hall of fame


def test_ga_on_all_eight_states_of_a_full_model():
    """N = 8, every state observed: the GA with its default (original) settings matches the exact search."""
    train = planted_runs(30, seed=21, subsets=True)
    model = fast_model(epochs=3, hidden=24).fit(train)
    obs = observed_states(train)
    assert len(obs) == 8
    exact = desired_states(model, obs, method="exhaustive", top=3)
    ga = desired_states(model, obs, method="ga", seed=0, top=3)
    assert ga.desired == exact.desired
    assert ga.predicted_fitness == pytest.approx(exact.predicted_fitness)


def test_unobserved_states_are_never_selected(planted_model):
    """Even when the network happens to rate an unseen state highly, it is left out of every candidate."""
    model, train = planted_model
    rigged = copy.deepcopy(model)
    with torch.no_grad():  # make unseen state 7 look very good to the network
        rigged.net_.fc_in.weight[:, 7] = rigged.net_.fc_in.weight[:, list(PLANTED)].sum(1) * 10
    x = np.zeros((2, 8))
    x[0, list(PLANTED)] = 1 / 3
    x[1, [*PLANTED, 7]] = 1 / 4
    assert rigged.predict(x)[1] > rigged.predict(x)[0]  # the rigging worked
    for method in ("exhaustive", "ga"):
        res = desired_states(rigged, observed_states(train), method=method, ga_settings={"generations": 20})
        assert all(7 not in s and 6 not in s for s, _ in res.top)
        assert res.unobserved == (6, 7)


def test_binary_query_differs_from_fractions(planted_model):
    model, train = planted_model
    res = desired_states(model, observed_states(train), query="binary", top=3)
    assert res.query == "binary"
    x = np.zeros(8)
    x[list(res.desired)] = 1.0
    assert model.predict(x)[0] == pytest.approx(res.predicted_fitness, rel=1e-6)


def test_bad_arguments(planted_model):
    model, _ = planted_model
    with pytest.raises(SwarmkitError, match="empty"):
        desired_states(model, [])
    with pytest.raises(SwarmkitError, match="0..7"):
        desired_states(model, [0, 9])
    with pytest.raises(SwarmkitError, match="method"):
        desired_states(model, [0, 1], method="anneal")
    with pytest.raises(SwarmkitError, match="unknown key"):
        desired_states(model, [0, 1], method="ga", ga_settings={"popsize": 5})
    mask = np.zeros(8, dtype=bool)
    mask[[2, 5]] = True
    assert desired_states(model, mask).observed == (2, 5)


def test_to_json_has_the_keys_the_optimiser_reads(planted_model):
    model, train = planted_model
    res = desired_states(model, observed_states(train), top=2)
    data = json.loads(res.to_json())
    assert data["case"] == "A" and data["desired"] == list(PLANTED)
    assert data["unobserved"] == [6, 7] and len(data["top"]) == 2
    assert isinstance(res, DesiredStates)


def test_exhaustive_n16_batches(planted_model):
    """2^16 - 1 sets through the chunked exhaustive path (a 16-state network, untrained is enough here)."""
    model = fast_model(16, epochs=1).fit(planted_runs(2, n_states=16, seed=1))
    res = desired_states(model, np.arange(16), top=4)
    assert res.n_evaluated == 2**16 - 1 and len(res.top) == 4
    # The exhaustive answer is no worse than any of 500 random sets.
    rng = np.random.default_rng(0)
    bits = rng.integers(0, 2, (500, 16)).astype(float)
    bits = bits[bits.sum(1) > 0]
    assert model.predict(bits / bits.sum(1, keepdims=True)).max() <= res.predicted_fitness + 1e-9


def test_cli_desired_states(tmp_path, planted_model, capsys):
    train_dir = tmp_path / "train"
    write_dataset(train_dir, "A", count_runs(6, n_states=8, seed=5, observed=OBSERVED))
    model, _ = planted_model
    pt, _ = model.save(tmp_path / "model1.pt")
    out = tmp_path / "desired.json"
    argv = ["desired-states", "--model", str(pt), "--train", str(train_dir), "--out", str(out)]
    assert main(argv) == 0
    data = json.loads(out.read_text())
    assert data["case"] == "A" and data["desired"] == list(PLANTED)
    assert data["unobserved"] == [6, 7] and data["model_trained_on_this_data"] is False
    # The GA's seed is the step's own stream of the root seed (0 here), not the root seed itself.
    assert data["seed"] == seeding.int_seed(seeding.step_seed(0, "A", "desired")) != 0
    assert "S_des = [1, 3, 4]" in capsys.readouterr().out
    before = out.read_text()

    # A model of another case: refused, nothing overwritten.
    b1 = fast_model(16, epochs=1).fit(planted_runs(2, n_states=16))
    b1.case = "B1"
    b1_pt, _ = b1.save(tmp_path / "b1.pt")
    assert main(["desired-states", "--model", str(b1_pt), "--train", str(train_dir), "--out", str(out)]) == 2
    assert "trained for case 'B1', expected case 'A'" in capsys.readouterr().err
    # An empty dataset: refused.
    write_dataset(tmp_path / "empty", "A", [])
    assert (
        main(["desired-states", "--model", str(pt), "--train", str(tmp_path / "empty"), "--out", str(out)])
        == 2
    )
    assert "has no runs" in capsys.readouterr().err
    assert out.read_text() == before


def test_loaded_model_gives_same_answer(tmp_path, planted_model):
    model, train = planted_model
    pt, _ = model.save(tmp_path / "m.pt")
    back = MicroMacroModel.load(pt, case="A")
    obs = observed_states(RunSet.of(train))
    assert desired_states(back, obs).top == desired_states(model, obs).top
