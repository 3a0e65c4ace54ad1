"""Verification (Propositions 1-2, deadlocks) on hand-built models, Table 2 output, and the CLI steps."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
import table2a
from conftest import counts_dataset

from swarmkit.cli import main
from swarmkit.errors import SwarmkitError
from swarmkit.model2.estimator import TransitionModel
from swarmkit.verify.propositions import (
    DEADLOCK_DESIRED_ONLY,
    DEADLOCK_NONE,
    DEADLOCK_POSSIBLE,
    format_ids,
    pagerank_analysis,
    verify,
)

DES_A = [1, 2, 3, 4, 5]


def table2a_model() -> tuple[TransitionModel, np.ndarray]:
    """Table 2A's situation (tests/table2a.py) and its policy."""
    return table2a.model(), table2a.POLICY.copy()


def test_table2a_counterexamples_grouped_by_source():
    model, policy = table2a_model()
    r = verify(model, policy, DES_A, "A")
    assert r.static == [1, 2, 3, 4]
    assert r.unobserved == [6, 7]
    assert r.deadlock == DEADLOCK_DESIRED_ONLY  # static states are all desired
    p1, p21, p22 = r.conditions
    assert (p1.name, p1.outcome, p1.counterexamples) == ("P 1", False, {0: [3, 4, 5]})
    assert (p21.name, p21.outcome, p21.counterexamples) == ("P 2.1", True, {})
    assert (p22.name, p22.outcome, p22.counterexamples) == ("P 2.2", False, {0: [3, 4, 5]})
    assert not r.livelock_free
    md = r.to_markdown()
    assert "| Condition | Outcome | Counterexamples |" in md
    assert "| P 1 | False | Missing paths:<br>(0, {3,4,5}) |" in md
    assert "| P 2.1 | True | - |" in md
    assert "S_static = {s1, s2, s3, s4}" in md and "S_des = {s1, s2, s3, s4, s5}" in md
    assert "No information on s6 and s7." in md
    assert "s0 = 0 neighbours" in md  # labels of the states mentioned
    doc = json.loads(r.to_json())
    assert doc["conditions"][0]["counterexamples"] == [{"from": 0, "to": [3, 4, 5]}]
    assert doc["conditions"][0]["text"] == "Missing paths: (0, {3,4,5})"
    assert doc["static"] == [1, 2, 3, 4] and doc["unobserved"] == [6, 7]


def test_planted_static_undesired_state_without_environment_exit():
    """s0 is static and undesired, and the environment only keeps it in s0: a deadlock; P 2.1 fails."""
    n = 4
    c = np.zeros((2, n, n), dtype=np.int64)
    for i in range(n):
        for j in range(n):
            c[0, i, j] = 1 + i + j  # actions connect everything
    c[1, 0, 0] = 5  # environment: s0 stays s0
    c[1, 1, 2] = c[1, 2, 1] = c[1, 3, 1] = 2
    model = TransitionModel().fit(c)
    policy = np.array([[0.0, 0.8, 0.8, 0.8]]).T
    r = verify(model, policy, [2, 3], _case(n, 1))
    assert r.static == [0]
    assert r.deadlock == DEADLOCK_POSSIBLE and r.deadlock_states == [0]
    p1, p21, p22 = r.conditions
    assert not p1.outcome and p1.counterexamples == {0: [2, 3]}
    assert not p21.outcome and p21.counterexamples == {0: [0]}
    assert "No exit to a non-static state in E:<br>(0, {0})" in r.to_markdown()
    assert "s0" in r.deadlock_text()
    # give s0 an environment exit to a non-static state: P 2.1 now holds, the static state remains
    c[1, 0, 1] = 1
    r2 = verify(TransitionModel().fit(c), policy, [2, 3], _case(n, 1))
    assert r2.condition("P 2.1").outcome
    # P 2.2 looks only at non-static states: s1..s3 reach everything (s0 as a node)
    assert r2.condition("P 2.2").outcome and r2.proposition2 and r2.livelock_free


def test_planted_unreachable_desired_state():
    """s3 is desired but no action ever leads into it: every undesired state misses it (P 1, P 2.2)."""
    n = 4
    c = np.zeros((2, n, n), dtype=np.int64)
    for i in range(n):
        for j in range(3):
            c[0, i, j] = 2
    c[1, 3, 0] = 1
    c[1, 0, 3] = 1  # the environment can bring a robot to s3, actions cannot
    model = TransitionModel().fit(c)
    r = verify(model, np.full((n, 1), 0.5), [1, 3], _case(n, 1))
    assert r.static == [] and r.deadlock == DEADLOCK_NONE
    assert r.condition("P 1").counterexamples == {0: [3], 2: [3]}
    assert r.condition("P 2.2").counterexamples == {0: [3], 1: [3], 2: [3]}
    assert r.condition("P 2.1").outcome  # vacuous: no static undesired state


def test_strongly_connected_model_passes_everything():
    rng = np.random.default_rng(0)
    n, m = 16, 8
    c = rng.integers(1, 5, size=(m + 1, n, n)).astype(np.int64)
    model = TransitionModel(case="B1").fit(c)
    policy = rng.random((n, m))
    policy /= policy.sum(axis=1, keepdims=True)
    r = verify(model, policy, list(range(1, 16)), "B1")
    assert [c.outcome for c in r.conditions] == [True, True, True]
    assert r.static == [] and r.deadlock == DEADLOCK_NONE and r.unobserved == []
    assert r.alpha_outside == []
    md = r.to_markdown()
    assert "S_static = ∅" in md and "S_des = {s1-s15}" in md
    assert md.count("| True | - |") == 3


def test_several_actions_static_only_when_chosen_actions_have_no_data():
    """M > 1: S_static from the raw row sum of H_π (before its normalisation), with a tolerance."""
    n, m = 3, 2
    c = np.zeros((m + 1, n, n), dtype=np.int64)
    c[0] = 1  # action 0 has data everywhere, action 1 nowhere
    c[2, 0, 1] = 1
    model = TransitionModel().fit(c)
    policy = np.array([[0.0, 1.0], [0.0005, 0.9995], [0.5, 0.5]])
    r = verify(model, policy, [2], _case(n, m))
    assert r.static == [0, 1]  # s1's 0.0005 on the action with data is below the tolerance
    r0 = verify(model, policy, [2], _case(n, m), static_tol=0.0)
    assert r0.static == [0]


def test_original_labels_kept_when_unobserved_states_are_in_the_middle():
    """The original re-indexed after deleting isolates; here an unseen s1 leaves the other labels intact."""
    c = np.zeros((2, 4, 4), dtype=np.int64)
    c[0, 0, 2] = c[0, 2, 3] = c[0, 3, 0] = 3
    c[1, 0, 0] = 1
    model = TransitionModel().fit(c)
    policy = np.array([[1.0, 1.0, 0.0, 1.0]]).T  # s2 static
    r = verify(model, policy, [3], _case(4, 1))
    assert r.unobserved == [1]
    assert r.static == [2]
    assert r.condition("P 1").counterexamples == {0: [3], 2: [3]}


def test_format_ids_ranges():
    assert format_ids([3, 4, 5]) == "{3,4,5}"
    assert format_ids([12, 13, *range(15, 30)]) == "{12,13,15-29}"
    assert format_ids(range(1, 16), "s") == "{s1-s15}"


def test_case_mismatches_rejected():
    model, policy = table2a_model()
    with pytest.raises(SwarmkitError, match="case A"):
        verify(model, policy, DES_A, "B1")
    with pytest.raises(SwarmkitError, match="empty"):
        verify(model, policy, [], "A")
    with pytest.raises(SwarmkitError, match="none of the desired"):
        verify(model, policy, [6, 7], "A")


def test_pagerank_analysis_shapes_and_tags():
    model, policy = table2a_model()
    a = pagerank_analysis(model, None, policy, DES_A)
    assert a.training_policy == "mean random policy"
    assert a.tags == ["transitional"] + ["desired"] * 5 + ["no information"] * 2
    for pr in (a.pr_H, a.pr_E, a.pr_train, a.pr_opt):
        assert sum(pr) == pytest.approx(1.0) and pr[6] == pr[7] == 0.0
    np.testing.assert_allclose(a.delta, np.array(a.pr_opt) - np.array(a.pr_train))
    # the optimised-looking policy (move only when alone) shifts PageRank from s0 to desired states
    assert a.delta[0] < 0 and sum(a.delta[1:6]) > 0
    assert a.fpr_opt > a.fpr_train
    json.loads(a.to_json())


def _case(n_states: int, n_actions: int):
    """An ad-hoc case study of the given shape (the hand-built models are not one of the paper's)."""
    from swarmkit.cases.base import CaseStudy

    return CaseStudy(  # data-only: verification reads the models, never a simulator
        name=f"T{n_states}x{n_actions}",
        title="test",
        controller=None,
        state_labels=tuple(f"state {s}" for s in range(n_states)),
        action_labels=tuple(f"a{k}" for k in range(n_actions)),
        policy_kind="bernoulli" if n_actions == 1 else "categorical",
        policy_meaning="test",
        fitness=None,
        model1_hidden=30,
        model1_lr=1e-5,
    )


# ---------------------------------------------------------------------- CLI steps, end to end
def test_step_defaults_match_library():
    """The core's keyword defaults (for library callers) equal the steps' Settings (CLI, workflow)."""
    from swarmkit.optimize import optimizer as optimize
    from swarmkit.steps import optimize as opt_step
    from swarmkit.steps import verify as ver_step
    from swarmkit.verify import propositions as v

    opt, ver = opt_step.Settings(), ver_step.Settings()
    assert (opt.population, opt.generations) == (optimize.POPULATION, optimize.GENERATIONS)
    assert (ver.static_tol, ver.edge_tol) == (v.STATIC_TOL, v.EDGE_TOL)


def test_cli_model2_optimize_verify_end_to_end(tmp_path, capsys):
    model, _ = table2a_model()
    per_run = np.stack([np.stack([model.counts_actions_[0], model.counts_env_])] * 3)
    counts_dataset(tmp_path / "train", "A", per_run)
    m2 = tmp_path / "model2.json"
    conv = tmp_path / "convergence.parquet"
    argv = ["model2", "--dataset", str(tmp_path / "train"), "--out", str(m2), "--convergence-out", str(conv)]
    assert main(argv) == 0
    assert "no information on state(s) 6, 7" in capsys.readouterr().out
    table = pd.read_parquet(conv)
    assert list(table.columns) == ["runs_seen", "action", "from_state", "to_state", "diff"]
    assert set(table["runs_seen"]) == {1, 2, 3}
    assert np.allclose(table["diff"], 0.0)  # three identical runs: the estimate never moves
    loaded = TransitionModel.load(m2, case="A")
    np.testing.assert_array_equal(loaded.counts_actions_[0], 3 * model.counts_actions_[0])
    des = tmp_path / "desired.json"
    des.write_text(json.dumps({"case": "A", "desired": DES_A}))
    pol = tmp_path / "policy.yaml"
    log = tmp_path / "opt.json"
    args = ["optimize", "--model2", str(m2), "--desired", str(des), "--seed", "0", "--generations", "15"]
    assert main([*args, "--no-progress", "--log", str(log), "--out", str(pol)]) == 0
    from swarmkit.policy import read_policy

    p = read_policy(pol, case="A")
    assert p.metadata["fpr_best"] >= p.metadata["fpr_initial"]
    assert json.loads(log.read_text())["logbook"][0]["gen"] == 0
    md, js, pr = tmp_path / "t2.md", tmp_path / "t2.json", tmp_path / "pagerank_analysis.csv"
    vargs = ["verify", "--model2", str(m2), "--policy", str(pol), "--desired", str(des)]
    assert main([*vargs, "--out-md", str(md), "--out-json", str(js), "--pagerank-out", str(pr)]) == 0
    assert "| P 1 |" in md.read_text()
    assert json.loads(js.read_text())["case"] == "A"
    frame = pd.read_csv(pr)
    assert len(frame) == 8
    for col in ("state", "label", "desired", "pagerank_H", "pagerank_E", "delta"):  # what Figs. 9-10 read
        assert col in frame.columns
    assert frame["desired"].tolist() == [False, True, True, True, True, True, False, False]

    # bad inputs: one clear error each (exit 2, one line), nothing overwritten
    before = {f: f.read_bytes() for f in (pol, md, js)}
    des_b1 = tmp_path / "des_b1.json"
    des_b1.write_text(json.dumps({"case": "B1", "desired": [1, 2]}))
    empty = tmp_path / "empty.json"
    empty.write_text(json.dumps({"case": "A", "desired": []}))
    other = TransitionModel(case="B1").fit(np.ones((1, 9, 16, 16), dtype=np.int64))
    m2_b1 = tmp_path / "b1.json"
    other.save(m2_b1)
    capsys.readouterr()

    def opt(model_file, desired_file):
        return ["optimize", "--model2", str(model_file), "--desired", str(desired_file), "--seed", "0",
                "--generations", "2", "--no-progress", "--out", str(pol)]  # fmt: skip

    def ver(model_file, policy_file, desired_file):
        return ["verify", "--model2", str(model_file), "--policy", str(policy_file), "--desired",
                str(desired_file), "--out-md", str(md), "--out-json", str(js)]  # fmt: skip

    pol_b1 = tmp_path / "policy_b1.yaml"
    from swarmkit.policy import Policy, write_policy

    write_policy(pol_b1, Policy("B1", np.full((16, 8), 1 / 8)))
    for argv, msg in [
        (opt(m2, des_b1), "expected case 'A'"),  # desired states of another case
        (opt(m2, empty), "empty"),  # empty S_des
        (opt(m2_b1, des), "expected case 'B1'"),  # model of another case than the desired states
        (ver(m2_b1, pol, des_b1), "expected a policy for case B1"),  # policy of the wrong case
        (ver(m2, pol, empty), "empty"),
        (ver(m2, pol_b1, des), "expected a policy for case A"),
    ]:
        assert main(argv) == 2
        err = capsys.readouterr().err.strip()
        assert msg in err and len(err.splitlines()) == 1, err
    assert {f: f.read_bytes() for f in (pol, md, js)} == before


def test_optimize_step_seeds_the_ga_from_the_case_stream(tmp_path):
    """The GA's seed is step_seed(root, case, "optimize"): each case gets its own, the root is recorded."""
    from swarmkit import seeding
    from swarmkit.policy import read_policy
    from swarmkit.steps import optimize as step

    model, _ = table2a_model()
    m2 = tmp_path / "model2.json"
    model.save(m2)
    des = tmp_path / "desired.json"
    des.write_text(json.dumps({"case": "A", "desired": [1, 2, 3, 4, 5]}))
    out = tmp_path / "policy.yaml"
    settings = step.Settings(seed=7, generations=2, population=4, progress=False)
    result = step.run(settings, step.Inputs(model2=m2, desired=des), step.Outputs(policy=out))
    expected = seeding.int_seed(seeding.step_seed(7, "A", "optimize"))
    assert result.seed == expected != seeding.int_seed(seeding.step_seed(7, "B1", "optimize"))
    meta = read_policy(out, case="A").metadata
    assert meta["seed"] == 7 and meta["ga_seed"] == expected
