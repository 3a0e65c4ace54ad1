"""Standard and model-based hybrid evolution: GA mechanics, seeding, checkpoint/resume, the hybrid's
model-based individual, outputs and the CLI. Tiny settings (population 6, 2 reruns, T = 10 s) keep each test
well under a few seconds."""

from __future__ import annotations

import random
import zipfile

import numpy as np
import pandas as pd
import pytest
from conftest import numba_threads_at_least

from swarmkit.cases import get_case
from swarmkit.errors import SwarmkitError
from swarmkit.evolution import (
    LOGBOOK_COLUMNS,
    EvolutionSettings,
    Simulator,
    evolve,
    initial_genes,
    read_checkpoint,
    vary,
)
from swarmkit.sim.plan import parse_robots
from swarmkit.steps.evolve import write_logbook

STATS = ["generation", "mean", "std", "max", "min", "simulations", "model_based_fitness"]


def tiny(**kw) -> EvolutionSettings:
    base = {
        "generations": 3,
        "population": 6,
        "reruns": 2,
        "duration": 10.0,
        "root_seed": 3,
        "pr_population": 6,
        "pr_generations": 10,
    }
    base.update(kw)
    return EvolutionSettings(**base)


# ---------------------------------------------------------------------------------------------- GA pieces
def test_vary_is_seeded_and_leaves_global_random_alone():
    genes = initial_genes(10, 8, random.Random(1))
    fit = np.linspace(0.0, 1.0, 10)
    random.seed(12345)
    before = random.getstate()
    a = vary(genes, fit, random.Random(7))
    assert random.getstate() == before
    b = vary(genes, fit, random.Random(7))
    c = vary(genes, fit, random.Random(8))
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)
    assert a.shape == genes.shape
    assert np.all((a >= 0.0) & (a <= 1.0))


def test_tournament_favours_fit_individuals():
    # Selection pressure: with distinct genomes, the fittest genome's genes appear in offspring more often
    # than the least fit's (tournament of 3 can never pick the worst unless all 3 draws are the worst).
    n = 40
    genes = np.repeat(np.arange(n, dtype=np.float64)[:, None] / n, 4, axis=1)
    fit = np.arange(n, dtype=np.float64)
    counts = np.zeros(n)
    rng = random.Random(0)
    for _ in range(20):
        off = vary(genes, fit, rng)
        for row in off:
            match = np.flatnonzero(np.all(genes == row, axis=1))
            counts[match] += 1
    assert counts[-5:].sum() > 5 * counts[:5].sum()


def test_parse_robots_and_their_range():
    assert parse_robots("10-19") == (10, 19)
    assert parse_robots("30") == (30, 30)
    for bad in ("x", "1-2-3"):
        with pytest.raises(SwarmkitError, match="--robots"):
            parse_robots(bad)
    for bad in ("19-10", "0-3"):  # the grammar is the dataset's; the range is the evolution's to check
        with pytest.raises(SwarmkitError, match="robots"):
            EvolutionSettings(robots=parse_robots(bad))


def test_settings_are_validated():
    with pytest.raises(SwarmkitError, match="variant"):
        EvolutionSettings(variant="lamarckian")
    with pytest.raises(SwarmkitError, match="population"):
        EvolutionSettings(population=1)
    with pytest.raises(SwarmkitError, match="robots"):
        EvolutionSettings(robots=(5, 2))


# ---------------------------------------------------------------------------------------------- simulations
def test_simulator_seeds_swarm_sizes_and_batches_in_one_call():
    case = get_case("A")
    sim = Simulator(case, tiny(robots=(10, 19)))
    pol = [np.full((8, 1), 0.5)] * 3
    specs = sim.specs(pol, first_run=0)
    assert len(specs) == 6
    sizes = [s.n_robots for s in specs]
    assert all(10 <= n <= 19 for n in sizes)
    assert [s.n_robots for s in sim.specs(pol, first_run=0)] == sizes
    # the run counter decides the seeds: a shifted counter gives other runs
    shifted = [s.n_robots for s in sim.specs(pol, first_run=6)]
    assert shifted != sizes or [s.seed.spawn_key for s in specs] != [
        s.seed.spawn_key for s in sim.specs(pol, first_run=6)
    ]


def test_batch_samples_line_up_with_the_runs():
    from swarmkit.evolution import batch_samples
    from swarmkit.sim.engine import simulate

    case = get_case("A")
    sim = Simulator(case, tiny())
    specs = sim.specs([np.full((8, 1), 0.7)], first_run=0)
    result = simulate(case, specs, 5.0)
    samples = batch_samples(result, case.n_states)
    assert [s.run_id for s in samples] == list(range(len(specs)))
    for s in samples:
        assert s.P_s.shape == (len(s.F_g), case.n_states)
        np.testing.assert_allclose(s.P_s.sum(axis=1), 1.0)


@pytest.mark.parametrize("name", ["A", "B1", "C"])
@pytest.mark.parametrize("every", [1, 3])
def test_histogram_samples_are_the_logged_samples(name, every):
    """Model 1's samples from the engine's state histogram equal those derived from the robot log (P_s
    rows, F_g, times, bit for bit), and so do the observed states."""
    from swarmkit.evolution import batch_samples
    from swarmkit.evolution.evaluation import histogram_samples, observed_states
    from swarmkit.sim.engine import simulate
    from swarmkit.sim.fitness import simulate_fitness

    case = get_case(name)
    sim = Simulator(case, tiny(robots=(10, 19)))
    specs = sim.specs([case.random_policy(np.random.default_rng(k)) for k in range(3)], first_run=0)
    duration = 30.0 if name == "C" else 10.0  # C: robots without a state yet, instants where none has one
    logged = simulate(case, specs, duration)
    fit = simulate_fitness(case, specs, duration, counts=True, state_hist=True)
    want = batch_samples(logged, case.n_states, every)
    got = histogram_samples(fit.state_hist, fit.log_time, fit.log_fitness, every)
    assert len(got) == len(want) == len(specs)
    for g, w in zip(got, want, strict=True):
        assert g.run_id == w.run_id
        for field in ("times", "P_s", "F_g"):
            a, b = getattr(g, field), getattr(w, field)
            assert a.dtype == b.dtype and a.shape == b.shape
            np.testing.assert_array_equal(a, b)
    observed = fit.state_hist.sum(axis=(0, 1)) > 0
    np.testing.assert_array_equal(observed, observed_states(logged, case.n_states))


@pytest.mark.parametrize("name", ["A", "C"])
def test_simulator_histogram_and_log_paths_agree(name):
    case = get_case(name)
    settings = tiny(robots=(10, 19), model1_max_samples=40)
    genes = np.random.default_rng(1).uniform(size=(3, case.n_states * case.n_actions))
    a = Simulator(case, settings).evaluate(genes, 0, models=True)
    b = Simulator(case, settings, samples_from="log").evaluate(genes, 0, models=True)
    for field in ("fitness", "run_fitness", "counts", "observed"):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field))
    for g, w in zip(a.samples, b.samples, strict=True):
        for x, y in zip(g, w, strict=True):
            np.testing.assert_array_equal(x, y)
    with pytest.raises(ValueError, match="samples_from"):
        Simulator(case, settings, samples_from="robots")


#: The hybrid's logbook and last model-based individual, population 6, 2 reruns, 2 generations, root seed 3,
#: Model 1 samples capped at 50 per pass (strided), exact headings (trig_resync 1), recorded with main's code
#: before the hybrid used the engine's state histogram (commit cc51a67, Model 1's samples from the robot
#: log): the same bits now.
RECORDED_HYBRID = {
    "A": (
        10.0,
        [
            (1, 1.0682578995078995, 0.04536925976079278, 1.1458333333333335, 1.0, 26, 1.0909090909090908),
            (2, 1.1181881299528358, 0.0744126995883818, 1.2487179487179487, 1.0555555555555556, 40,
             1.2487179487179487),
        ],
        {"desired": [2], "predicted_fitness": 1.0555893283708948, "fpr": 0.15448125475159805},
        224,
    ),
    "B1": (
        10.0,
        [
            (1, 1.0123626373626373, 0.01750138722858638, 1.0384615384615383, 1.0, 26, 1.0),
            (2, 1.0230820105820104, 0.01682092986692054, 1.0416666666666665, 1.0, 40, 1.0),
        ],
        {"desired": [10], "predicted_fitness": 1.0388265387131974, "fpr": 7.999993749523624},
        224,
    ),
    "C": (
        20.0,
        [
            (1, 1.5780833333333435, 0.5952069959732899, 2.2679999999999927, 0.4880000000000111, 26,
             1.8630000000000173),
            (2, 2.8799166666666474, 1.833966339582663, 5.71299999999999, 0.2719999999999354, 40,
             5.71299999999999),
        ],
        {"desired": [20, 23], "predicted_fitness": 0.5941363397409639, "fpr": 0.6558343321187197},
        191,
    ),
}  # fmt: skip


@pytest.mark.parametrize("name", sorted(RECORDED_HYBRID))
def test_hybrid_logbook_is_the_recorded_one(name):
    duration, rows, info, n_samples = RECORDED_HYBRID[name]
    settings = tiny(
        variant="model-based", generations=2, duration=duration, model1_max_samples=50, trig_resync=1
    )
    res = evolve(get_case(name), settings, progress=False)
    got = [tuple(r) for r in res.logbook[STATS].itertuples(index=False)]
    assert got == rows
    got_info = {k: res.state.model_based_info[k] for k in info}
    # Model 1's prediction is float32 torch arithmetic, whose kernels (and so its last bits) differ between
    # CPUs of one machine type (AVX2 / AVX-512): equal to float32 precision, not to the bit. Everything
    # simulated (the logbook above), S_des and F_pr are bit-exact.
    assert got_info.pop("predicted_fitness") == pytest.approx(info["predicted_fitness"], rel=1e-6)
    assert got_info == {k: v for k, v in info.items() if k != "predicted_fitness"}
    assert res.state.models.n_samples == n_samples


#: The logbook of case A, root seed 5, population 8, 3 generations (5 reruns, 10-19 robots, 200 s),
#: recorded with the code before the evolution/ package (commit cca047d): the refactor keeps its bits.
RECORDED_STANDARD = [
    (1, 1.2388304403929404, 0.11457903099958047, 1.3730519480519479, 1.0333333333333334),
    (2, 1.326792304917305, 0.09692579896724411, 1.5243423243423244, 1.2263492063492063),
    (3, 1.3206979825729825, 0.08844730931041164, 1.4416666666666667, 1.1355555555555554),
]


def test_standard_logbook_is_the_recorded_one():
    res = evolve(get_case("A"), EvolutionSettings(generations=3, population=8, root_seed=5), progress=False)
    got = [tuple(r) for r in res.logbook[["generation", "mean", "std", "max", "min"]].itertuples(index=False)]
    assert got == RECORDED_STANDARD


# ---------------------------------------------------------------------------------------------- evolution
def test_standard_evolution_is_reproducible_and_seeded():
    case = get_case("A")
    a = evolve(case, tiny(), progress=False)
    b = evolve(case, tiny(), progress=False)
    c = evolve(case, tiny(rep=1), progress=False)
    pd.testing.assert_frame_equal(a.logbook[STATS], b.logbook[STATS])
    assert not a.logbook["mean"].equals(c.logbook["mean"])
    lb = a.logbook
    assert list(lb.columns[: len(LOGBOOK_COLUMNS)]) == list(LOGBOOK_COLUMNS)
    assert lb["generation"].tolist() == [1, 2, 3]
    assert (lb["variant"] == "standard").all()
    assert (lb["min"] <= lb["mean"]).all() and (lb["mean"] <= lb["max"]).all()
    # every individual is re-simulated every generation: population x reruns per generation
    assert lb["simulations"].tolist() == [6 * 2 * g for g in (2, 3, 4)]
    # the logbook's last row describes the final population
    assert lb["mean"].iloc[-1] == pytest.approx(a.state.fitness.mean())
    assert a.best_fitness == a.state.fitness.max()


def test_categorical_genomes_become_normalised_policies():
    case = get_case("B1")
    res = evolve(case, tiny(generations=1, population=4, reruns=1), progress=False)
    assert res.best_policy.shape == (16, 8)
    np.testing.assert_allclose(res.best_policy.sum(axis=1), 1.0)


@pytest.mark.parametrize("variant", ["standard", "model-based"])
def test_resume_gives_the_uninterrupted_logbook(tmp_path, variant):
    case = get_case("A")
    full = evolve(case, tiny(variant=variant), checkpoint=tmp_path / "full.ckpt", progress=False)
    ckpt = tmp_path / "part.ckpt"
    evolve(case, tiny(variant=variant, generations=1), checkpoint=ckpt, progress=False)
    resumed = evolve(case, tiny(variant=variant), checkpoint=ckpt, resume=True, progress=False)
    pd.testing.assert_frame_equal(full.logbook[STATS], resumed.logbook[STATS])
    np.testing.assert_array_equal(full.state.genes, resumed.state.genes)
    np.testing.assert_array_equal(full.best_policy, resumed.best_policy)
    if variant == "model-based":
        np.testing.assert_array_equal(full.state.models.counts, resumed.state.models.counts)
        x = np.eye(8)
        np.testing.assert_array_equal(
            full.state.models.model1.predict(x), resumed.state.models.model1.predict(x)
        )


def test_checkpoint_is_json_and_npy_without_pickle(tmp_path):
    case = get_case("A")
    ckpt = tmp_path / "mb.ckpt"
    evolve(case, tiny(variant="model-based", generations=1), checkpoint=ckpt, progress=False)
    with zipfile.ZipFile(ckpt) as zf:
        names = zf.namelist()
    assert "state.json" in names
    assert all(n == "state.json" or n.endswith(".npy") for n in names)
    meta, arrays = read_checkpoint(ckpt)  # np.load(allow_pickle=False) inside
    assert meta["generation"] == 1
    assert len(meta["python_random_state"][1]) == 625
    assert "bit_generator" in meta["numpy_state"]
    assert arrays["genes"].shape == (6, 8)
    assert arrays["hybrid/counts"].shape == (2, 8, 8)
    assert any(k.startswith("model1/net/") for k in arrays)
    assert any(k.startswith("model1/adam/") for k in arrays)
    assert not list(tmp_path.glob(".*.tmp"))  # atomic writes leave no temporary files


def test_resume_refuses_other_settings_and_missing_files(tmp_path):
    case = get_case("A")
    ckpt = tmp_path / "c.ckpt"
    evolve(case, tiny(generations=1), checkpoint=ckpt, progress=False)
    with pytest.raises(SwarmkitError, match="population"):
        evolve(case, tiny(population=8), checkpoint=ckpt, resume=True, progress=False)
    with pytest.raises(SwarmkitError, match="case"):
        evolve(get_case("C"), tiny(), checkpoint=ckpt, resume=True, progress=False)
    with pytest.raises(SwarmkitError, match="does not exist"):
        evolve(case, tiny(), checkpoint=tmp_path / "nope.ckpt", resume=True, progress=False)
    (tmp_path / "junk.ckpt").write_text("not a zip")
    with pytest.raises(SwarmkitError, match="not a readable"):
        evolve(case, tiny(), checkpoint=tmp_path / "junk.ckpt", resume=True, progress=False)


def test_resume_refuses_a_checkpoint_of_the_other_engine(tmp_path, monkeypatch):
    """The lanes engine's runs have other bits (swarmkit.sim.lanes): an evolution continues on the engine
    that began it, or the refusal says which to use."""
    from swarmkit.sim import lanes

    if not lanes.numba_tested():
        pytest.skip("the lanes engine falls back to the scalar one on this numba")
    case = get_case("A")
    ckpt = tmp_path / "c.ckpt"
    evolve(case, tiny(generations=1), checkpoint=ckpt, progress=False)
    monkeypatch.setenv("SWARMKIT_ENGINE", "lanes")
    with pytest.raises(SwarmkitError, match=r"written by the scalar engine.*SWARMKIT_ENGINE=scalar"):
        evolve(case, tiny(generations=2), checkpoint=ckpt, resume=True, progress=False)
    lanes_ckpt = tmp_path / "l.ckpt"
    evolve(case, tiny(generations=1), checkpoint=lanes_ckpt, progress=False)
    evolve(case, tiny(generations=2), checkpoint=lanes_ckpt, resume=True, progress=False)  # same engine
    monkeypatch.delenv("SWARMKIT_ENGINE")
    with pytest.raises(SwarmkitError, match="written by the lanes engine"):
        evolve(case, tiny(generations=3), checkpoint=lanes_ckpt, resume=True, progress=False)


def test_model_based_individual_is_in_every_generation():
    case = get_case("A")
    seen = []

    def check(state):
        i = state.model_based_index
        info = state.model_based_info
        assert 0 <= i < state.settings.population
        assert info["generation"] == state.generation
        # it holds the PR-optimised policy's genome and that policy's own simulated fitness
        np.testing.assert_array_equal(state.genes[i], np.asarray(state.model_based_policy).ravel())
        assert state.fitness[i] == info["fitness"]
        # it replaced the worst offspring
        others = np.delete(state.fitness, i)
        assert info["replaced_fitness"] <= others.min()
        # the logbook row includes it
        row = state.logbook[-1]
        assert row["model_based_fitness"] == info["fitness"]
        assert row["mean"] == pytest.approx(state.fitness.mean())
        # every simulation so far, the model-based individual's own included, fed Model 2
        assert state.models.n_runs == state.run_counter
        assert state.models.counts.sum() > 0
        seen.append(state.generation)

    res = evolve(case, tiny(variant="model-based"), progress=False, on_generation=check)
    assert seen == [1, 2, 3]
    lb = res.logbook
    assert lb["model_based_fitness"].notna().all()
    # population x reruns offspring runs plus reruns model-based runs per generation
    assert lb["simulations"].tolist() == [12 + g * (12 + 2) for g in (1, 2, 3)]


def test_hybrid_models_are_reproducible():
    case = get_case("A")
    a = evolve(case, tiny(variant="model-based", generations=2), progress=False)
    b = evolve(case, tiny(variant="model-based", generations=2), progress=False)
    pd.testing.assert_frame_equal(a.logbook[STATS], b.logbook[STATS])
    assert a.state.model_based_info == b.state.model_based_info


@pytest.mark.parametrize("method", ["exact", "ga"])
def test_hybrid_pagerank_optimiser_is_chosen_by_pr_method(method):
    res = evolve(get_case("A"), tiny(variant="model-based", generations=1, pr_method=method), progress=False)
    info = res.state.model_based_info
    assert info["pr_method"] == method
    assert np.isfinite(info["fpr"]) and info["fpr"] >= 0


# ---------------------------------------------------------------------------------------------- outputs, CLI
def test_cli_writes_logbook_and_policy(tmp_path):
    from swarmkit.cli import main
    from swarmkit.policy import read_policy

    lb, pol, ck = tmp_path / "lb.csv", tmp_path / "best.yaml", tmp_path / "ev.ckpt"
    args = [
        "evolve", "A", "--variant", "model-based", "--generations", "1", "--population", "4",
        "--reruns", "2", "--robots", "10-12", "--duration", "10", "--seed", "5", "--rep", "2",
        "--pr-generations", "5", "--checkpoint", str(ck), "--out-logbook", str(lb),
        "--out-policy", str(pol), "--no-progress", "--threads", "1",
    ]  # fmt: skip
    assert main(args) == 0
    table = pd.read_csv(lb)
    assert list(table.columns[:7]) == list(LOGBOOK_COLUMNS)
    assert table["variant"].tolist() == ["model-based"]
    assert table["seed"].tolist() == [2] and table["root_seed"].tolist() == [5]
    policy = read_policy(pol, case="A")
    assert policy.metadata["variant"] == "model-based"
    assert policy.metadata["fitness"] == pytest.approx(table["max"].iloc[-1])
    # resume to 2 generations appends one row and keeps the first
    args[args.index("--generations") + 1] = "2"
    assert main([*args, "--resume"]) == 0
    table2 = pd.read_csv(lb)
    assert table2["generation"].tolist() == [1, 2]
    cols = list(LOGBOOK_COLUMNS[2:])
    pd.testing.assert_frame_equal(table2.iloc[:1][cols], table[cols], check_dtype=False)


def test_cli_errors_are_one_line(tmp_path, capsys):
    from swarmkit.cli import main

    rc = main(
        ["evolve", "A", "--robots", "9-3", "--out-logbook", str(tmp_path / "a.csv"), "--out-policy",
         str(tmp_path / "b.yaml")]
    )  # fmt: skip
    assert rc == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--robots" in err[0]


def test_logbook_feeds_the_evolution_figure(tmp_path, monkeypatch):
    """The logbooks drawn as Fig. 11: one line per (variant, seed) through its generations' mean fitness, and
    the PNG and PDF written, the PNG showing the model-based lines' green (the figure, not just a path)."""
    from PIL import Image

    from swarmkit.plots import _common
    from swarmkit.plots.evolution import plot_evolution

    drawn = {}
    save = _common.save
    monkeypatch.setattr(_common, "save", lambda fig, out: drawn.setdefault("fig", fig) and save(fig, out))
    case = get_case("A")
    paths = []
    for variant in ("standard", "model-based"):
        for rep in (0, 1):
            res = evolve(case, tiny(variant=variant, rep=rep, generations=2), progress=False)
            paths.append(write_logbook(tmp_path / f"{variant}_{rep}.csv", res.logbook))
    table = pd.concat([pd.read_csv(p) for p in paths], ignore_index=True)
    out = plot_evolution(table, case="A", out=tmp_path / "fig11")
    assert [p.suffix for p in out] == [".png", ".pdf"]
    assert all(p.is_file() and p.stat().st_size > 0 for p in out)
    lines = drawn["fig"].axes[0].collections
    assert len(lines) == 2  # standard, then model-based
    for coll, variant in zip(lines, ("standard", "model-based"), strict=True):
        d = table[table["variant"] == variant].sort_values(["seed", "generation"])
        want = [g[["generation", "mean"]].to_numpy(float) for _, g in d.groupby("seed", sort=True)]
        got = coll.get_segments()
        assert len(got) == len(want) == 2, variant
        for a, b in zip(got, want, strict=True):
            np.testing.assert_allclose(a, b)
    png = np.asarray(Image.open(out[0]).convert("RGB")).reshape(-1, 3).astype(int)
    green = np.array([0x00, 0x9E, 0x73])
    assert (np.abs(png - green).sum(axis=1) < 30).sum() > 200  # the model-based lines are in the picture


def test_logbook_does_not_depend_on_the_number_of_threads():
    import numba

    numba_threads_at_least(2)
    case = get_case("A")
    old = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = evolve(case, tiny(variant="model-based", generations=2), progress=False)
        numba.set_num_threads(2)
        two = evolve(case, tiny(variant="model-based", generations=2), progress=False)
    finally:
        numba.set_num_threads(old)
    pd.testing.assert_frame_equal(one.logbook[STATS], two.logbook[STATS])


@pytest.mark.slow
@pytest.mark.parametrize("name", ["B1", "B2", "C"])
def test_trig_resync_keeps_the_evolutions_fitness_distribution(name):
    """``trig_resync`` (changes bits) against the exact headings, on what an evolution simulates: a
    paper-scale population (100 individuals x 5 reruns, U{10..19} robots, the case's duration, the
    evolution's run seeds) evaluated with both. The individuals' fitness (the GA's selection input) keeps its
    distribution: paired mean difference within 4 standard errors, two-sample Kolmogorov-Smirnov distance of
    the 500 runs' F_g(T) below its 0.1 % critical value (1.95 sqrt(2 / n)), and the individuals' ranking
    nearly the same (Spearman correlation of their fitness > 0.9)."""
    case = get_case(name)
    genes = initial_genes(100, case.n_states * case.n_actions, random.Random(2020))
    exact = Simulator(case, EvolutionSettings(root_seed=2020, trig_resync=1)).evaluate(genes, 0, models=False)
    fast = Simulator(case, EvolutionSettings(root_seed=2020, trig_resync=20)).evaluate(genes, 0, models=False)
    a, b = exact.run_fitness.ravel(), fast.run_fitness.ravel()
    # (B's runs nearly all end with the same F_g(T); tests/test_sim_fitness.py shows the option in use)
    d = exact.fitness - fast.fitness
    assert abs(d.mean()) < 4 * d.std(ddof=1) / np.sqrt(d.size) + 1e-12
    grid = np.union1d(a, b)
    cdf_a = np.searchsorted(np.sort(a), grid, "right")
    cdf_b = np.searchsorted(np.sort(b), grid, "right")
    assert np.max(np.abs(cdf_a - cdf_b)) / a.size < 1.95 * np.sqrt(2.0 / a.size)
    rank_a = np.argsort(np.argsort(exact.fitness))
    rank_b = np.argsort(np.argsort(fast.fitness))
    assert np.corrcoef(rank_a, rank_b)[0, 1] > 0.9


def test_trig_resync_changes_nothing_for_case_a():
    """A's particle agents have no heading: the setting leaves its evolution's bits alone."""
    import dataclasses

    base = tiny(generations=1, trig_resync=1)
    a = evolve(get_case("A"), base, progress=False)
    b = evolve(get_case("A"), dataclasses.replace(base, trig_resync=20), progress=False)
    pd.testing.assert_frame_equal(a.logbook[STATS], b.logbook[STATS])


def test_settings_saved_before_trig_resync_mean_the_exact_headings():
    """A checkpoint written before the setting existed ran with exact headings: it reads as trig_resync 1, so
    resuming it under the new default is refused rather than continued with other numerics."""
    saved = EvolutionSettings().to_json()
    del saved["trig_resync"]
    assert EvolutionSettings.from_json(saved).trig_resync == 1
    assert EvolutionSettings().trig_resync == 20
