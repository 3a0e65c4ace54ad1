"""Model 1 (swarmkit.model1.estimator): learning, correlations, determinism, persistence, the CLI steps."""

from __future__ import annotations

import copy
import json
import random

import numpy as np
import pandas as pd
import pytest
import torch

from swarmkit.cli import main
from swarmkit.data.io import hash_table
from swarmkit.data.runs import RunSet
from swarmkit.errors import SwarmkitError
from swarmkit.model1.estimator import (
    CURVE_COLUMNS,
    MicroMacroModel,
    evaluate,
    pearson_per_run,
    sample_prediction,
)
from swarmkit.model1.files import sidecar_path
from swarmkit.model1.network import MLP
from swarmkit.steps.model1 import model1_seed

PLANTED = (1, 3, 4)


def planted_fitness(p: np.ndarray, planted=PLANTED) -> np.ndarray:
    """F = 1 + 29 (sum_{s in S*} min(P_s, 1/|S*|) - sum_{s not in S*} P_s).

    F rises with the fraction of robots in the planted states S*, but only while they are spread over all of
    them: over the sets B queried as B / sum(B) it is maximal exactly at B = S* (F = 30), with a wide margin
    to the next best (a subset of S* loses 29/|S*| per missing state, an extra state loses more), so the
    search must find S* itself.
    """
    k = len(planted)
    inside = np.minimum(p[:, list(planted)], 1.0 / k).sum(axis=1)
    outside = p.sum(axis=1) - p[:, list(planted)].sum(axis=1)
    return 1.0 + 29.0 * (inside - outside)


def planted_counts(
    rng: np.random.Generator,
    n_states: int,
    n_samples: int,
    n_robots: int,
    observed=None,
    subsets: bool = False,
):
    """Per-sample robot counts per state of one run: a random distribution drifting over time.

    By default a sparse Dirichlet distribution with a random drift of its logits; with ``subsets`` the run
    moves from "uniform over a random set of states" to "uniform over another", which covers the points
    that the S_des search queries (B / sum(B)).
    """
    states = np.arange(n_states) if observed is None else np.asarray(observed)
    counts = np.zeros((n_samples, n_states), dtype=np.int64)
    if subsets:
        ends = []
        for _ in range(2):
            mask = rng.random(len(states)) < 0.5
            mask[rng.integers(len(states))] = True
            ends.append(mask / mask.sum())
        for t in range(n_samples):
            a = t / max(1, n_samples - 1)
            counts[t, states] = rng.multinomial(n_robots, (1 - a) * ends[0] + a * ends[1])
        return counts
    base = np.log(rng.dirichlet(np.full(len(states), 0.4)) + 1e-3)
    drift = rng.normal(0.0, 3.0, len(states))
    for t in range(n_samples):
        logits = base + drift * t / max(1, n_samples - 1)
        p = np.exp(logits - logits.max())
        counts[t, states] = rng.multinomial(n_robots, p / p.sum())
    return counts


def planted_runs(
    n_runs: int,
    *,
    n_states: int = 8,
    n_samples: int = 40,
    seed: int = 0,
    noise: float = 0.3,
    observed=None,
    constant_every: int = 0,
    subsets: bool = False,
):
    """Runs (run_id, times, P_s, F_g) with F = planted_fitness(P_s) + noise.

    ``constant_every=k`` gives every k-th run a constant F_g (as a one-robot aggregation run has).
    """
    rng = np.random.default_rng(seed)
    runs = []
    for r in range(n_runs):
        n = int(rng.integers(5, 31))
        counts = planted_counts(rng, n_states, n_samples, n, observed, subsets)
        p = counts / counts.sum(axis=1, keepdims=True)
        f = planted_fitness(p) + rng.normal(0.0, noise, n_samples)
        if constant_every and r % constant_every == 0:
            f = np.ones(n_samples)
        runs.append((r, 0.5 * np.arange(1, n_samples + 1), p, f))
    return runs


def fast_model(n_states: int = 8, **kw) -> MicroMacroModel:
    """A small, quick-learning configuration (tests only; the paper's rates need far more steps)."""
    params = {"hidden": 16, "lr": 3e-3, "batch_size": 16, "epochs": 3, "seed": 0}
    params.update(kw)
    return MicroMacroModel(n_states, **params)


@pytest.fixture(scope="module")
def trained():
    train = planted_runs(60, seed=1)
    val = planted_runs(20, seed=2)
    model = fast_model().fit(train, {"vs1": val}, record_every=20)
    return model, train, val


# ---------------------------------------------------------------------------------------------- learning
def test_learns_planted_relationship_on_held_out_runs(trained):
    model, _, val = trained
    assert model.score(val) > 0.9
    curve = model.learning_curve_
    assert list(curve.columns) == list(CURVE_COLUMNS)
    assert curve.runs_seen.tolist() == [0, 20, 40, 60]
    # It learned from the data: the untrained network is far worse than the trained one.
    assert curve["mean"].iloc[-1] > curve["mean"].iloc[0] + 0.2
    assert model.metrics_["vs1"]["mean"] == pytest.approx(curve["mean"].iloc[-1])
    # Predictions come back in F_g's units (the target is standardised inside): the error is small next to
    # the spread of F_g over the validation samples.
    p = np.concatenate([r[2] for r in val])
    f = np.concatenate([r[3] for r in val])
    assert np.sqrt(np.mean((model.predict(p) - f) ** 2)) < 0.5 * f.std()


def test_fit_is_partial_fit_once_per_run():
    run = planted_runs(1, seed=3)
    a = fast_model().fit(run)
    b = fast_model().partial_fit(run)  # one run: the scaling of its samples is the training set's
    assert b.n_steps_ == a.n_steps_
    for (ka, va), (kb, vb) in zip(a.net_.state_dict().items(), b.net_.state_dict().items(), strict=True):
        assert ka == kb and torch.equal(va, vb)


def test_partial_fit_learns_caps_its_samples_and_resumes_exactly():
    rng = np.random.default_rng(0)
    w = np.arange(8, dtype=np.float64)
    pairs = [(p, p @ w) for p in (rng.dirichlet(np.ones(8), size=100) for _ in range(20))]
    x = np.concatenate([p for p, _ in pairs])
    y = np.concatenate([f for _, f in pairs])
    m = MicroMacroModel(8, hidden=30, lr=1e-3, batch_size=50, epochs=1, seed=1, keep_snapshots=False)
    m.partial_fit(pairs[:2])
    scale = (m.target_mean_, m.target_std_)
    before = np.corrcoef(m.predict(x), y)[0, 1]
    steps = m.n_steps_
    for _ in range(15):
        m.partial_fit(pairs, max_samples=1000)
    assert m.n_steps_ - steps == 15 * 1000 // 50  # the cap, not the 2000 samples, sets the steps
    assert (m.target_mean_, m.target_std_) == scale  # the first batch fixed the scaling
    after = np.corrcoef(m.predict(x), y)[0, 1]
    assert np.isfinite(after) and after > 0.95 and after > before
    # weights, Adam moments and the batch order restore exactly
    meta, arrays = m.training_state()
    m2 = MicroMacroModel(8, hidden=30, lr=1e-3, batch_size=50, epochs=1, seed=99, keep_snapshots=False)
    m2.set_training_state(meta, arrays)
    np.testing.assert_array_equal(m.predict(x), m2.predict(x))
    m.partial_fit(pairs, max_samples=1000)
    m2.partial_fit(pairs, max_samples=1000)
    np.testing.assert_array_equal(m.predict(x), m2.predict(x))


def test_record_every_and_final_point():
    model = fast_model(epochs=1).fit(planted_runs(7, seed=3), {"a": planted_runs(3, seed=4)}, record_every=3)
    assert model.learning_curve_.runs_seen.tolist() == [0, 3, 6, 7]
    assert model.n_steps_ == 7 * 3  # 40 samples per run in batches of 16 -> 3 steps per pass
    assert sorted(model.snapshots_) == [0, 3, 6, 7]


def test_constant_runs_are_excluded_and_counted(trained):
    model, _, _ = trained
    val = planted_runs(12, seed=5, constant_every=4)  # runs 0, 4, 8 constant
    df = evaluate(model, val)
    assert df.constant.tolist() == [r % 4 == 0 for r in range(12)]
    assert df.pearson[df.constant].isna().all() and df.pearson[~df.constant].notna().all()
    curve = fast_model(epochs=1).fit(planted_runs(4, seed=6), [RunSet.of(val, name="vs")]).learning_curve_
    assert (curve.n_constant_excluded == 3).all() and (curve.n_runs == 9).all()
    # The mean is over the 9 informative runs only (the original would have counted three runs as 1.0).
    assert model.score(val) == pytest.approx(df.pearson[~df.constant].mean())


def test_pearson_per_run_matches_numpy():
    rng = np.random.default_rng(0)
    lengths = [5, 1, 7, 4, 6]
    true = rng.normal(size=sum(lengths))
    true[13:17] = 2.0  # run 3 constant
    pred = rng.normal(size=true.size)
    pred[16:] = 0.5  # run 4: constant prediction -> 0
    offsets = np.concatenate([[0], np.cumsum(lengths)])
    r, constant = pearson_per_run(pred, true, offsets)
    assert constant.tolist() == [False, True, False, True, False]
    for k in (0, 2):
        a, b = offsets[k], offsets[k + 1]
        assert r[k] == pytest.approx(np.corrcoef(pred[a:b], true[a:b])[0, 1], abs=1e-12)
    assert r[4] == 0.0 and np.isnan(r[1]) and np.isnan(r[3])


@pytest.mark.parametrize("tied", [False, True])
def test_hand_written_gradient_equals_autograd(tied):
    torch.manual_seed(0)
    net = MLP(8, 12, 3, tied)
    x, y = torch.rand(17, 8), torch.randn(17)
    net.zero_grad()
    torch.nn.functional.mse_loss(net(x), y).backward()
    ref = {k: p.grad.clone() for k, p in net.named_parameters()}
    net.mse_grad_(x, y)
    for k, p in net.named_parameters():
        torch.testing.assert_close(p.grad, ref[k], rtol=1e-5, atol=1e-7)


def test_architecture_untied_by_default_tied_on_request():
    untied = MLP(8, 30, 3)
    tied = MLP(8, 30, 3, tied=True)
    count = lambda net: sum(p.numel() for p in net.parameters())  # noqa: E731
    assert count(untied) - count(tied) == 2 * (30 * 30 + 30)
    assert len({id(m) for m in untied._linears()}) == 5 and len({id(m) for m in tied._linears()}) == 3


# ---------------------------------------------------------------------------------------------- determinism
def test_same_seed_bit_identical_weights_and_curve():
    train, val = planted_runs(12, seed=7), planted_runs(4, seed=8)
    torch.manual_seed(123)
    before_rng = torch.get_rng_state()
    threads = torch.get_num_threads()
    a = fast_model(seed=5).fit(train, {"v": val}, record_every=4)
    b = fast_model(seed=5).fit(train, {"v": val}, record_every=4)
    c = fast_model(seed=6).fit(train, {"v": val}, record_every=4)
    sa, sb, sc = (m.net_.state_dict() for m in (a, b, c))
    assert all(torch.equal(sa[k], sb[k]) for k in sa)
    assert not all(torch.equal(sa[k], sc[k]) for k in sa)
    pd.testing.assert_frame_equal(a.learning_curve_, b.learning_curve_, check_exact=True)
    # The caller's torch RNG and thread count are left as they were.
    assert torch.equal(torch.get_rng_state(), before_rng)
    assert torch.get_num_threads() == threads


def test_streams_runs_in_the_given_order():
    train = planted_runs(6, seed=9)
    a = fast_model(epochs=1).fit(train)
    b = fast_model(epochs=1).fit(train[::-1])
    assert not torch.equal(a.net_.fc_out.weight, b.net_.fc_out.weight)


# ---------------------------------------------------------------------------------------------- persistence
def test_save_load_round_trip(tmp_path, trained):
    model, _, val = trained
    model = copy.deepcopy(model)
    model.case = "A"
    pt, side = model.save(tmp_path / "m.pt")
    assert side == tmp_path / "m.json" and sidecar_path(pt) == side
    raw = torch.load(pt, weights_only=True)  # tensors only: loadable without unpickling code
    assert all(isinstance(v, torch.Tensor) for v in raw.values())
    meta = json.loads(side.read_text())
    assert meta["case"] == "A" and meta["architecture"]["hidden"] == 16
    assert meta["training_data"]["n_runs"] == 60 and len(meta["training_data"]["runs_hash"]) == 64
    assert meta["normalisation"]["target"] == "standardize"
    assert len(meta["learning_curve"]) == 4 and meta["metrics"]["vs1"]["n_runs"] == 20
    back = MicroMacroModel.load(pt, case="A")
    p = np.concatenate([r[2] for r in val])
    np.testing.assert_array_equal(back.predict(p), model.predict(p))
    pd.testing.assert_frame_equal(back.learning_curve_, model.learning_curve_, check_dtype=False)
    assert back.get_params() == model.get_params()
    # The snapshots reproduce the recorded learning curve on the validation set.
    again = back.curve_on(RunSet.of(val, name="vs1"))
    np.testing.assert_allclose(again["mean"], model.learning_curve_["mean"], rtol=0, atol=1e-12)


def test_state_dict_round_trip_and_its_errors(trained):
    """The estimator's learned state (every attribute ending in _) is one state dict that a fresh model of
    the same hyper-parameters loads (what Model 1's files write and read); an unfitted model has none, and
    weights of another architecture are refused by name."""
    from swarmkit.errors import NotFittedError

    model, _, val = trained
    state = model.state_dict()
    assert set(state["learned"]) == {*MicroMacroModel.LEARNED, "learning_curve_"}
    assert all(k.startswith(("net.", "snapshot.")) for k in state["tensors"])
    back = MicroMacroModel(**model.get_params()).load_state_dict(state)
    p = np.concatenate([r[2] for r in val])
    np.testing.assert_array_equal(back.predict(p), model.predict(p))
    assert sorted(back.snapshots_) == sorted(model.snapshots_) and back.runs_seen_ == model.runs_seen_
    pd.testing.assert_frame_equal(back.learning_curve_, model.learning_curve_, check_dtype=False)
    with pytest.raises(NotFittedError, match="not trained"):
        fast_model().state_dict()
    with pytest.raises(SwarmkitError, match="weights do not fit the architecture"):
        fast_model(hidden=8).load_state_dict(state)
    with pytest.raises(SwarmkitError, match="target_mean_"):
        fast_model().load_state_dict({**state, "learned": {**state["learned"], "target_mean_": None}})


def test_same_seed_same_files(tmp_path):
    """Two trainings with one seed write byte-identical weights and sidecar files."""
    train, val = planted_runs(5, seed=1), planted_runs(2, seed=3)
    for k in (1, 2):
        fast_model(epochs=1).fit(train, {"v": val}, record_every=2).save(tmp_path / f"m{k}.pt")
    assert (tmp_path / "m1.pt").read_bytes() == (tmp_path / "m2.pt").read_bytes()
    assert (tmp_path / "m1.json").read_text() == (tmp_path / "m2.json").read_text()


def test_load_rejects_another_case_unless_cross_case(tmp_path, trained):
    model, _, val = trained
    model = copy.deepcopy(model)
    model.case = "B1"
    pt, _ = model.save(tmp_path / "b1.pt")
    with pytest.raises(SwarmkitError, match="trained for case 'B1', expected case 'B2'"):
        MicroMacroModel.load(pt, case="B2")
    cross = MicroMacroModel.load(pt, case="B2", cross_case=True)
    b2 = RunSet.of(val, name="vs1", case="B2")
    with pytest.raises(SwarmkitError, match="cross-case"):
        evaluate(cross, b2)
    assert evaluate(cross, b2, cross_case=True).pearson.notna().all()


def test_load_errors_are_clear(tmp_path, trained):
    model, _, _ = trained
    with pytest.raises(SwarmkitError, match="not found"):
        MicroMacroModel.load(tmp_path / "none.pt")
    pt, side = model.save(tmp_path / "m.pt")
    meta = json.loads(side.read_text())
    side.write_text(json.dumps({**meta, "format": "other"}))
    with pytest.raises(SwarmkitError, match="format"):
        MicroMacroModel.load(pt)
    side.write_text(json.dumps(meta))
    pt.write_bytes(b"not a torch file")
    with pytest.raises(SwarmkitError, match="not a readable tensor state_dict"):
        MicroMacroModel.load(pt)


def test_wrong_input_width_and_bad_hyperparameters():
    with pytest.raises(SwarmkitError, match="8 local states, expected 16"):
        fast_model(16).fit(planted_runs(2))
    with pytest.raises(SwarmkitError, match="batch_size"):
        MicroMacroModel(8, hidden=30, lr=1e-5, batch_size=0)
    with pytest.raises(SwarmkitError, match="no samples"):
        fast_model().fit([])


def test_hash_table_sensitive_to_values_not_index():
    df = pd.DataFrame({"run_id": [0, 1], "policy": [[0.1, 0.2], [0.3, 0.4]], "arena": ["a", "b"]})
    h = hash_table(df)
    assert hash_table(df.set_axis([5, 6])) == h
    changed = df.copy()
    changed.at[1, "policy"] = [0.3, 0.41]
    assert hash_table(changed) != h


def test_sample_prediction_picks_median_run(trained):
    model, _, val = trained
    rs = RunSet.of(val, name="vs1")
    sample = sample_prediction(model, rs)
    scores = model.correlations(rs).pearson.sort_values()
    assert sample.pearson.iloc[0] == pytest.approx(scores.iloc[(len(scores) - 1) // 2])
    assert list(sample.columns) == ["run_id", "time", "F_true", "F_pred", "pearson"]


# ---------------------------------------------------------------------------------------------- CLI
def write_dataset(folder, case: str, runs, dataset: str = "train") -> None:
    """A dataset folder whose log reproduces ``runs`` (from :func:`planted_runs` counts) exactly."""
    from swarmkit.cases import get_case
    from swarmkit.data.io import write_table
    from swarmkit.data.schemas import TABLES

    study = get_case(case)
    config = {"case": case, "dataset": dataset}
    rows = {k: [] for k in ("run_id", "time", "robot", "state", "fitness")}
    for run_id, times, counts, fitness in runs:
        for t, c, f in zip(times, counts, fitness, strict=True):
            states = np.repeat(np.arange(len(c)), c)
            rows["run_id"] += [run_id] * len(states)
            rows["time"] += [t] * len(states)
            rows["robot"] += list(range(len(states)))
            rows["state"] += states.tolist()
            rows["fitness"] += [f] * len(states)
    log = pd.DataFrame(rows)
    log["x"] = log["y"] = log["heading"] = 0.0
    n_runs = len(runs)
    runs_table = pd.DataFrame(
        {
            "run_id": np.arange(n_runs, dtype=np.int32),
            "case": case,
            "dataset": dataset,
            "root_seed": 0,
            "n_robots": [int(r[2][0].sum()) for r in runs],
            "arena": "square20",
            "duration": 20.0,
            "policy_source": "random",
            "policy": [list(np.full(study.n_states * study.n_actions, 0.5)) for _ in range(n_runs)],
            "fitness": [float(r[3][-1]) for r in runs],
        }
    )
    tables = {"runs": runs_table, "log": log, "transitions": None}
    folder.mkdir(parents=True, exist_ok=True)
    for name, table in tables.items():
        if table is None or len(table) == 0:
            table = TABLES[name].empty_table()  # typed columns even without rows
        write_table(folder / f"{name}.parquet", name, table, config=config)


def count_runs(n_runs: int, *, n_states: int, seed: int, n_samples: int = 20, observed=None):
    """Runs as (run_id, times, counts, F_g) for :func:`write_dataset`."""
    rng = np.random.default_rng(seed)
    out = []
    for r in range(n_runs):
        counts = planted_counts(rng, n_states, n_samples, int(rng.integers(3, 12)), observed)
        p = counts / counts.sum(axis=1, keepdims=True)
        out.append(
            (r, 0.5 * np.arange(1, n_samples + 1), counts, planted_fitness(p) + rng.normal(0, 0.3, n_samples))
        )
    return out


@pytest.fixture(scope="module")
def datasets(tmp_path_factory):
    root = tmp_path_factory.mktemp("ds")
    write_dataset(root / "a_train", "A", count_runs(8, n_states=8, seed=1, observed=range(6)))
    for k in (1, 2):
        write_dataset(root / f"a_vs{k}", "A", count_runs(4, n_states=8, seed=10 + k), dataset=f"vs{k}")
    write_dataset(root / "b1_train", "B1", count_runs(5, n_states=16, seed=3))
    write_dataset(root / "b2_vs1", "B2", count_runs(4, n_states=16, seed=4), dataset="vs1")
    write_dataset(root / "a_empty", "A", [])
    return root


def test_cli_train_evaluate_round_trip(tmp_path, datasets, capsys):
    out = tmp_path / "model1.pt"
    argv = ["train-model1", "--train", str(datasets / "a_train"), "--validate", str(datasets / "a_vs1")]
    argv += [str(datasets / "a_vs2"), "--names", "VS1", "VS2", "--out", str(out), "--epochs", "1"]
    argv += ["--record-every", "4", "--seed", "3"]
    assert main(argv) == 0
    assert "VS1: mean correlation" in capsys.readouterr().out
    meta = json.loads(out.with_suffix(".json").read_text())
    assert meta["case"] == "A" and meta["hyperparameters"]["hidden"] == 30  # Table 1 for A
    # the network's seed is the seeding contract's for (root seed 3, case A, "model1"), not 3 itself
    assert meta["hyperparameters"]["lr"] == 1e-5 and meta["hyperparameters"]["seed"] == model1_seed(3, "A")
    assert model1_seed(3, "A") != model1_seed(3, "B1")
    assert meta["training_data"]["path"] == str(datasets / "a_train")
    curve = pd.read_csv(tmp_path / "learning_curve.csv")
    assert set(curve["set"]) == {"VS1", "VS2"} and curve.runs_seen.max() == 8

    scores, pred = tmp_path / "scores.csv", tmp_path / "prediction_vs1.csv"
    argv = ["evaluate-model1", "--model", str(out), "--data", str(datasets / "a_vs1")]
    assert main([*argv, "--out", str(scores), "--prediction-out", str(pred)]) == 0
    table = pd.read_csv(scores)
    assert len(table) == 4 and {"run_id", "pearson", "constant"} <= set(table.columns)
    sample = pd.read_csv(pred)
    assert {"time", "F_true", "F_pred"} <= set(sample.columns) and len(sample) == 20
    assert main([*argv, "--prediction-out", str(pred), "--prediction-run", "2"]) == 0
    assert set(pd.read_csv(pred).run_id) == {2}
    assert main(argv) == 2  # nothing to write
    assert "nothing to write" in capsys.readouterr().err
    curve_out = tmp_path / "curve.csv"
    assert main([*argv, "--out", str(curve_out), "--curve", "--name", "VS1"]) == 0
    again = pd.read_csv(curve_out)
    np.testing.assert_allclose(again["mean"], curve[curve["set"] == "VS1"]["mean"], atol=1e-9)
    # --curve-out puts the curve elsewhere.
    other = tmp_path / "sub" / "curve_a.csv"
    argv = ["train-model1", "--train", str(datasets / "a_train"), "--out", str(tmp_path / "m2.pt")]
    assert main([*argv, "--epochs", "1", "--curve-out", str(other)]) == 0
    assert other.exists()


def test_cli_rejects_other_case_and_empty_data_without_overwriting(tmp_path, datasets, capsys):
    b1 = tmp_path / "b1.pt"
    argv = ["train-model1", "--train", str(datasets / "b1_train"), "--out", str(b1), "--epochs", "1"]
    assert main(argv) == 0
    before = b1.read_bytes(), b1.with_suffix(".json").read_text()
    capsys.readouterr()

    # A dataset of another case as a validation set.
    argv = ["train-model1", "--train", str(datasets / "b1_train"), "--validate", str(datasets / "b2_vs1")]
    assert main([*argv, "--out", str(b1)]) == 2
    assert "case 'B2'" in capsys.readouterr().err
    # An empty dataset.
    assert main(["train-model1", "--train", str(datasets / "a_empty"), "--out", str(b1)]) == 2
    assert "has no runs" in capsys.readouterr().err
    # A model of another case, without and with --cross-case.
    scores = tmp_path / "s.csv"
    argv = ["evaluate-model1", "--model", str(b1), "--data", str(datasets / "b2_vs1"), "--out", str(scores)]
    assert main(argv) == 2
    assert "trained for case 'B1', expected case 'B2'" in capsys.readouterr().err
    assert not scores.exists()
    assert main([*argv, "--cross-case"]) == 0 and scores.exists()
    # Different number of states: refused even with --cross-case.
    argv = ["evaluate-model1", "--model", str(b1), "--data", str(datasets / "a_vs1"), "--out", str(scores)]
    assert main([*argv, "--cross-case"]) == 2
    assert "8 local states, expected 16" in capsys.readouterr().err
    assert (b1.read_bytes(), b1.with_suffix(".json").read_text()) == before


def test_global_python_random_untouched_by_training():
    random.seed(42)
    state = random.getstate()
    fast_model(epochs=1).fit(planted_runs(2, seed=1))
    assert random.getstate() == state
