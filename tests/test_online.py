"""Online learning (swarmkit.online, the online step): models, optimisation, determinism, outputs."""

from __future__ import annotations

import json

import numba
import numpy as np
import pytest
from conftest import numba_threads_at_least

from swarmkit.cases import get_case
from swarmkit.model2.estimator import TransitionModel
from swarmkit.online import initial_policy, run_online
from swarmkit.online import nelder_mead as nm
from swarmkit.online.exact import ExactOnline, shrink_actions, transition_upper_bound
from swarmkit.optimize.pagerank import fpr
from swarmkit.seeding import run_seed
from swarmkit.sim.arenas import SQUARE20
from swarmkit.sim.engine import Batch, RunSpec

DESIRED = {"A": [1, 2, 3, 4, 5], "B1": list(range(1, 16))}
TINY = {"arena": SQUARE20, "n_runs": 2, "n_robots": 8, "duration": 25.0}
NELDER_MEAD = nm.NelderMeadOnline(iterations=10, xatol=1e-8, fatol=1e-8)


def exact(**kw) -> ExactOnline:
    """The exact method with the online step's defaults, changed by ``kw``."""
    from dataclasses import replace

    from swarmkit.steps.online import Settings

    return replace(Settings(method="exact"), **kw).optimiser()


def _tiny(case: str, variant: str, seed: int = 5, optimiser=NELDER_MEAD):
    return run_online(get_case(case), variant, DESIRED[case], root_seed=seed, optimiser=optimiser, **TINY)


def _random_counts(rng: np.random.Generator, m: int, n: int, density: float) -> np.ndarray:
    mask = rng.random((m + 1, n, n)) < density
    return (rng.integers(1, 20, size=(m + 1, n, n)) * mask).astype(np.int64)


def _random_policy(case: str, rng: np.random.Generator) -> np.ndarray:
    return get_case(case).random_policy(rng)


# ------------------------------------------------------------------ models
@pytest.mark.parametrize("case", ["A", "B1", "C"])
def test_shared_model_is_the_sum_of_what_the_robots_counted(case):
    study = get_case(case)
    rng = np.random.default_rng(0)
    runs = [
        RunSpec(n_robots=n, policy=study.random_policy(rng), arena=SQUARE20, seed=run_seed(1, case, "t", i))
        for i, n in enumerate((6, 11))
    ]
    b = Batch(study, runs, 30.0, robot_counts=True)
    b.advance(77)
    b.advance()
    rc = b.robot_counts()
    assert rc.sum() > 0
    assert np.array_equal(rc.sum(axis=1), b.counts())
    assert not rc[0, 6:].any()  # padding robots of the smaller run count nothing
    if case != "C":  # every decision but each robot's first is one counted transition (C: at the nest only)
        assert rc.sum(axis=(1, 2, 3, 4)).tolist() == (b.n_decisions - np.array([6, 11])).tolist()


def test_robot_counts_change_nothing_else():
    study = get_case("B1")
    rng = np.random.default_rng(3)
    runs = [
        RunSpec(n_robots=9, policy=study.random_policy(rng), arena=SQUARE20, seed=run_seed(2, "B1", "t", 0))
    ]
    a = Batch(study, runs, 20.0)
    b = Batch(study, runs, 20.0, robot_counts=True)
    a.advance()
    b.advance()
    ra, rb = a.result(), b.result()
    assert np.array_equal(ra.counts, rb.counts)
    assert np.array_equal(ra.log_x, rb.log_x, equal_nan=True)
    assert np.array_equal(ra.log_fitness, rb.log_fitness, equal_nan=True)


def test_robot_policies_are_per_robot():
    study = get_case("A")
    runs = [RunSpec(n_robots=4, policy=np.full((8, 1), 0.5), arena=SQUARE20, seed=run_seed(2, "A", "t", 0))]
    b = Batch(study, runs, 10.0)
    pols = np.stack([np.full((8, 1), v) for v in (0.0, 0.2, 0.7, 1.0)])
    b.set_robot_policies(0, pols)
    assert np.array_equal(b.robot_policies(0), pols)
    b.set_policy(0, np.full((8, 1), 0.3))
    assert np.all(b.robot_policies(0) == 0.3)
    with pytest.raises(Exception, match="robot 2"):
        b.set_robot_policies(0, np.stack([np.full((8, 1), v) for v in (0.0, 0.2, 1.5, 1.0)]))


def test_local_models_differ_across_robots_and_policies_become_heterogeneous():
    r = _tiny("A", "local")
    assert r.counts.shape == (2, 8, 2, 8, 8)
    flat = r.counts.reshape(2, 8, -1)
    assert any(len({row.tobytes() for row in flat[k]}) > 1 for k in range(2))
    pol = r.policies.reshape(2, 8, -1)
    assert any(len({row.tobytes() for row in pol[k]}) > 1 for k in range(2))


def test_shared_model_gives_one_policy_per_run():
    r = _tiny("A", "shared")
    assert r.counts.shape == (2, 1, 2, 8, 8)
    assert np.all(r.policies == r.policies[:, :1])
    assert r.n_optimised.shape[1] == len(r.opt_time) > 0


# ------------------------------------------------------------------ optimisation
@pytest.mark.parametrize("case", ["A", "B1"])
def test_policies_stay_in_the_policy_space_and_fpr_never_drops(case):
    study = get_case(case)
    m, n = study.n_actions, study.n_states
    rng = np.random.default_rng(11)
    counts = np.stack([_random_counts(rng, m, n, d) for d in (0.05, 0.2, 0.6, 1.0) for _ in range(3)])
    pols = np.stack([_random_policy(case, rng) for _ in range(len(counts))])
    pols[0] = 0.0 if m == 1 else pols[0]  # a bernoulli policy on the border
    new, info = nm.optimise_policies(
        counts, np.arange(len(counts)), pols, DESIRED[case], iterations=10, xatol=0, fatol=0
    )
    assert np.all(new >= 0) and np.all(new <= 1)
    if m > 1:
        np.testing.assert_allclose(new.sum(axis=2), 1.0, atol=1e-12)
    done = info[:, 0] == nm.OPTIMISED
    assert done.any()
    assert np.all(info[done, 2] >= info[done, 1] - 1e-12)
    # the reported F_pr is the F_pr of the returned policy under the robot's Model 2
    for t in np.flatnonzero(done)[:4]:
        model = TransitionModel().fit(counts[t])
        des = [s for s in DESIRED[case] if model.observed_[s]]
        assert fpr(new[t], model, des) == pytest.approx(info[t, 2], rel=1e-9)
        assert fpr(pols[t], model, des) == pytest.approx(info[t, 1], rel=1e-9)


def test_every_online_round_keeps_policies_valid():
    """The engine validates every policy it is given (Batch.set_robot_policies), after every round."""
    r = _tiny("B1", "local")
    assert r.n_optimised.sum() > 0
    assert np.all(r.policies >= 0)
    np.testing.assert_allclose(r.policies.sum(axis=3), 1.0, atol=1e-9)


def test_a_robot_whose_model_is_empty_keeps_its_policy():
    rng = np.random.default_rng(2)
    pol = _random_policy("B1", rng)[None]
    empty = np.zeros((1, 9, 16, 16), np.int64)
    env_only = empty.copy()
    env_only[0, 8, 3, 4] = 5  # transitions, but none by an action of the robot's own
    no_desired = empty.copy()
    no_desired[0, 2, 0, 0] = 7  # only state 0 observed, which is not desired
    for counts, status in (
        (empty, nm.KEPT_EMPTY),
        (env_only, nm.KEPT_EMPTY),
        (no_desired, nm.KEPT_NO_DESIRED),
    ):
        new, info = nm.optimise_policies(counts, [0], pol, DESIRED["B1"], iterations=10, xatol=0, fatol=0)
        assert info[0, 0] == status
        assert np.array_equal(new, pol)


def test_unobserved_states_keep_their_rows():
    rng = np.random.default_rng(4)
    counts = np.zeros((1, 2, 8, 8), np.int64)
    counts[0, 0, 1, 2] = 3
    counts[0, 0, 2, 1] = 2
    counts[0, 1, 2, 0] = 4
    pol = rng.random((1, 8, 1))
    new, info = nm.optimise_policies(counts, [0], pol, DESIRED["A"], iterations=10, xatol=0, fatol=0)
    assert info[0, 0] == nm.OPTIMISED
    assert np.array_equal(new[0, 3:], pol[0, 3:])


@pytest.mark.parametrize("case,iterations", [("A", 10), ("A", 40), ("B1", 10)])
def test_nelder_mead_is_scipys(case, iterations):
    """The compiled Nelder-Mead returns what scipy.optimize.minimize(method="Nelder-Mead", adaptive) does."""
    optimize = pytest.importorskip("scipy.optimize")
    study = get_case(case)
    m, n = study.n_actions, study.n_states
    rng = np.random.default_rng(7)
    for _ in range(3):
        counts = _random_counts(rng, m, n, 0.7)
        obs_pos = np.empty(n, np.int64)
        obs, A, E, alpha, des, _ = nm._model(counts.astype(float), np.asarray(DESIRED[case]), obs_pos)
        k = len(obs)
        x0 = rng.random(k * m) * (rng.random(k * m) > 0.1)  # some zeros: the 0.00025 simplex step
        bufs = (np.empty((k, m)), np.empty((k, k)), np.empty(k), np.empty(k))

        def f(x, A=A, E=E, alpha=alpha, des=des, k=k, bufs=bufs):
            return nm._neg_fpr(np.ascontiguousarray(x), k, m, A, E, alpha, des, *bufs, 1e-8, 5000)

        ref = optimize.minimize(
            f,
            x0,
            method="Nelder-Mead",
            options={"maxiter": iterations + 1, "xatol": 1e-8, "fatol": 1e-8, "adaptive": True},
        )
        best, fbest, f0, nfev = nm.nelder_mead(x0, k, m, A, E, alpha, des, iterations, 1e-8, 1e-8, 1e-8, 5000)
        np.testing.assert_allclose(best, ref.x, rtol=0, atol=1e-12)
        assert fbest == pytest.approx(ref.fun, abs=1e-12)
        assert nfev == ref.nfev
        assert f0 == f(x0)


# ------------------------------------------------------------------ the exact method
@pytest.mark.parametrize("case", ["A", "B1"])
def test_exact_policies_are_valid_and_maximise_fpr_on_the_robots_model(case):
    from swarmkit.optimize.mdp import optimize_exact

    study = get_case(case)
    m, n = study.n_actions, study.n_states
    rng = np.random.default_rng(12)
    counts = np.stack([_random_counts(rng, m, n, d) for d in (0.1, 0.3, 0.8) for _ in range(3)])
    pols = np.stack([_random_policy(case, rng) for _ in range(len(counts))])
    opt = exact(prior=0.0, active_outside_desired=False, blind_spots=False)
    new, info = opt.optimise(
        counts,
        np.arange(len(counts)),
        pols,
        np.asarray(DESIRED[case]),
        start=initial_policy(study),
        seed=np.random.SeedSequence(1),
        round_index=0,
    )
    assert np.all(new >= 0) and np.all(new <= 1)
    if m > 1:
        np.testing.assert_allclose(new.sum(axis=2), 1.0, atol=1e-12)
    done = info[:, 0] == nm.OPTIMISED
    assert done.sum() >= 6
    assert np.all(info[done, 2] >= info[done, 1] - 1e-6)  # the maximum, up to the power iteration
    for t in np.flatnonzero(done):
        model = TransitionModel().fit(counts[t])
        des = [s for s in DESIRED[case] if model.observed_[s]]
        ref = optimize_exact(model, des)
        obs = model.observed_
        np.testing.assert_array_equal(new[t][obs], ref.policy[obs])  # the offline optimiser's rows
        np.testing.assert_array_equal(new[t][~obs], pols[t][~obs])  # unseen states keep the robot's rows
        assert fpr(new[t], model, des) == pytest.approx(info[t, 2], rel=1e-12)


def test_exact_keeps_the_robot_acting_outside_the_desired_states():
    rng = np.random.default_rng(3)
    counts = _random_counts(rng, 1, 8, 0.9)[None]
    pol = np.full((1, 8, 1), 0.5)
    des = np.asarray([1, 2, 3])
    for rule, expect_all_act in ((True, True), (False, None)):
        new, info = exact(active_outside_desired=rule).optimise(
            counts, [0], pol, des, start=pol[0], seed=np.random.SeedSequence(0), round_index=0
        )
        outside = [s for s in range(8) if s not in des]
        if expect_all_act:
            assert np.all(new[0, outside, 0] == 1.0)
            assert info[0, 4] == len(outside)
        else:
            assert info[0, 4] == 0


def test_blind_spots_need_evidence_that_the_action_does_not_matter():
    """State 0: every action leads to the same next-state distribution, with thousands of decisions: pinned
    to the starting row. State 3: the same, from 2 decisions per action: too little evidence, not pinned.
    State 5: the actions differ: decided by the optimiser."""
    m, n = 8, 16
    counts = np.zeros((1, m + 1, n, n))
    counts[0, :m, 0, 0] = 800
    counts[0, :m, 0, 1] = 200
    counts[0, :m, 3, 3] = 1
    counts[0, :m, 3, 1] = 1
    for k in range(m):
        counts[0, k, 5, k % 4 + 1] = 50
        counts[0, k, 1, k % 3 + 1] = 30
    counts[0, m, 1, 0] = 10
    start = np.full((n, m), 1 / m)
    pol = np.full((1, n, m), 1 / m)
    new, info = exact(prior=0.0).optimise(
        counts,
        [0],
        pol,
        np.asarray(DESIRED["B1"]),
        start=start,
        seed=np.random.SeedSequence(2),
        round_index=0,
    )
    assert info[0, 0] == nm.OPTIMISED and info[0, 4] == 1
    np.testing.assert_array_equal(new[0, 0], start[0])
    assert new[0, 3].max() == 1.0 and new[0, 5].max() == 1.0
    upper = transition_upper_bound(counts[0, :m], np.random.default_rng(0), n_boot=200, quantile=0.95)
    assert upper[0] < 0.05 < upper[3]
    assert np.isnan(upper[7])  # never seen


def test_shrinkage_adds_prior_decisions_of_the_pooled_row():
    rng = np.random.default_rng(9)
    c = _random_counts(rng, 8, 16, 0.3).astype(float)
    c[:8, 4] = 0.0  # a state no action left: nothing to pool, nothing added
    got = shrink_actions(c, 2.0)
    np.testing.assert_array_equal(got[-1], c[-1])  # the environment is no choice of the policy
    per_state = (c[:-1].sum(axis=(0, 2)) > 0).astype(float)
    np.testing.assert_allclose(got[:-1].sum(axis=2) - c[:-1].sum(axis=2), 2.0 * per_state[None].repeat(8, 0))
    np.testing.assert_array_equal(shrink_actions(c, 0.0), c)
    # an action never taken in a state is, after shrinkage, the pooled row of that state
    s = int(np.flatnonzero(per_state)[0])
    k = 0
    c[k, s] = 0.0
    got = shrink_actions(c, 2.0)
    pooled = c[:-1, s].sum(axis=0) / c[:-1, s].sum()
    np.testing.assert_allclose(got[k, s] / got[k, s].sum(), pooled)


def test_exact_online_rejects_bad_settings():
    from swarmkit.errors import SwarmkitError

    for bad in ({"prior": -1.0}, {"delta": 1.5}, {"n_boot": 0}, {"quantile": 1.0}):
        with pytest.raises(SwarmkitError, match="online"):
            exact(**bad)


@pytest.mark.parametrize("case,variant", [("A", "shared"), ("B1", "local")])
def test_exact_method_learns_and_is_deterministic(case, variant):
    a = _tiny(case, variant, 5, optimiser=exact())
    b = _tiny(case, variant, 5, optimiser=exact())
    assert a.method == "exact" and a.n_optimised.sum() > 0
    for name in ("fitness", "policies", "counts", "n_optimised", "fpr_after", "n_pinned"):
        assert np.array_equal(getattr(a, name), getattr(b, name), equal_nan=True), name
    if get_case(case).n_actions > 1:
        np.testing.assert_allclose(a.policies.sum(axis=3), 1.0, atol=1e-9)


# ------------------------------------------------------------------ determinism
def test_same_seed_same_result_other_seed_other_result():
    a, b, c = _tiny("A", "local", 5), _tiny("A", "local", 5), _tiny("A", "local", 6)
    for name in ("fitness", "policies", "counts", "n_optimised", "fpr_after"):
        assert np.array_equal(getattr(a, name), getattr(b, name), equal_nan=True), name
    assert not np.array_equal(a.counts, c.counts)


@pytest.mark.parametrize("case,variant", [("A", "local"), ("B1", "shared")])
def test_one_thread_and_two_threads_give_identical_results(case, variant):
    numba_threads_at_least(2)
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = _tiny(case, variant)
        numba.set_num_threads(2)
        two = _tiny(case, variant)
    finally:
        numba.set_num_threads(before)
    for name in ("fitness", "policies", "counts", "fpr_before", "fpr_after"):
        assert np.array_equal(getattr(one, name), getattr(two, name), equal_nan=True), name


def test_initial_policies():
    assert np.all(initial_policy(get_case("A")) == 0.5)
    assert np.all(initial_policy(get_case("B1")) == 1 / 8)


# ------------------------------------------------------------------ the step, its files and its figure
def test_step_writes_table_and_npz(tmp_path):
    from swarmkit.cli import main
    from swarmkit.online.table import read_table

    des = tmp_path / "desired.json"
    des.write_text(json.dumps({"case": "A", "desired": [1, 2, 3, 4, 5]}))
    out, npz = tmp_path / "o" / "local.parquet", tmp_path / "o" / "local.npz"
    argv = ["online", "A", "--variant", "local", "--runs", "2", "--robots", "6", "--duration", "12"]
    assert main([*argv, "--seed", "3", "--desired", str(des), "--out", str(out), "--npz", str(npz)]) == 0
    df = read_table(out)
    assert list(df.columns) == ["case", "method", "variant", "run", "time", "fitness"]
    assert sorted(df["run"].unique()) == [0, 1] and set(df["variant"]) == {"local"}
    assert set(df["method"]) == {"exact"}  # the step's default
    assert df["time"].max() == pytest.approx(12.0)
    with np.load(npz) as z:
        assert z["policies"].shape == (2, 6, 8, 1)
        assert z["counts"].shape == (2, 6, 2, 8, 8)
        assert json.loads(str(z["settings"]))["seed"] == 3
        np.testing.assert_array_equal(z["fitness"], df["fitness"].to_numpy().reshape(2, -1))


def test_figure_with_reference_lines(tmp_path):
    import pandas as pd

    from swarmkit.online.table import fitness_frame
    from swarmkit.plots.online import plot_online

    frames = [
        fitness_frame(_tiny("A", v, optimiser=o)) for v in ("local", "shared") for o in (NELDER_MEAD, exact())
    ]
    ref = pd.DataFrame(
        {
            "series": "Simulation-based",
            "run": [0, 0, 1, 1],
            "time": [24.5, 25.0] * 2,
            "fitness": [2.0, 3.0, 2.5, 3.5],
        }
    )
    paths = plot_online([*frames, ref], case="A", out=tmp_path / "fig12")
    assert [p.suffix for p in paths] == [".png", ".pdf"]
    assert all(p.stat().st_size > 0 for p in paths)


def test_reproduction_report_judges_the_online_claims(tmp_path):
    """The paper's claims are judged on the paper's method; the exact method's runs get rows of their own."""
    import pandas as pd

    from swarmkit.online.table import write_table
    from swarmkit.report.claims import build_rows
    from swarmkit.report.collect import collect

    t = np.arange(1, 401) * 0.5
    slopes = {("nelder-mead", "local"): 0.002, ("nelder-mead", "shared"): 0.01, ("exact", "local"): 0.0}
    for (method, variant), slope in slopes.items():
        rows = [
            {"case": "A", "method": method, "variant": variant, "run": r, "time": x}
            | {"fitness": 1.0 + slope * x + 0.01 * r}
            for r in range(4)
            for x in t
        ]
        write_table(tmp_path / "A" / "online" / method / f"{variant}.parquet", pd.DataFrame(rows), {})
    got = {r.claim: r for r in build_rows(collect(tmp_path, ["A"])) if r.claim.startswith("fig12")}
    assert got["fig12"].verdict == "reproduced"
    assert got["fig12-shared"].verdict == "reproduced"
    assert "last 50 s" in got["fig12"].ours
    assert got["fig12-exact"].verdict == "not reproduced"  # flat: F_g does not rise
    assert got["fig12-exact"].paper.startswith("(ours) with the exact optimiser")
    assert "fig12-exact-shared" not in got  # one variant only: nothing to compare
