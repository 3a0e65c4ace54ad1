"""The task suite (examples/, config/suite.yaml, workflow/rules/suite.smk, swarmkit.steps.suite;
docs/task-suite.md).

Default run (about a second, nothing compiled): the suite's declaration names installable case packages
whose modules load; each task's parts do what its docstring says, called as plain Python on a robot
stand-in (the engine compiles the same functions); the report's statistics and targets from result files
written with the real writers. Marked slow (CI's make test-slow): a short batch of each task in the engine
(one kernel compile per task, shared by the module), and the tiny suite end to end through the workflow.
"""

from __future__ import annotations

import json
import math
import re
import sys
import tomllib
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import yaml
from conftest import case_registry_restored

ROOT = Path(__file__).resolve().parents[1]
SUITE = yaml.safe_load((ROOT / "config" / "suite.yaml").read_text(encoding="utf-8"))
TINY = yaml.safe_load((ROOT / "config" / "suite-tiny.yaml").read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def suite():
    """Every task of config/suite.yaml, loaded by path as the workflow's `case_modules` loads them: name ->
    (module, case)."""
    from swarmkit.cases import get_case, load_case_modules

    with case_registry_restored():
        loaded = load_case_modules([str(ROOT / m) for m in SUITE["case_modules"]])
        out = {}
        for name in SUITE["cases"]:
            case = get_case(name)
            module = next(m for m in list(sys.modules.values()) if getattr(m, "CASE", None) is case)
            out[name] = (module, case)
        assert set(loaded) == set(SUITE["cases"])
        yield out


def test_the_declaration_names_one_installable_package_per_task(suite) -> None:
    """Each module of config/suite.yaml sits in its own package folder whose pyproject's entry point is the
    case it defines, and the tasks differ in what they test (issue 33's list)."""
    for path in SUITE["case_modules"]:
        module = ROOT / path
        project = tomllib.loads((module.parent / "pyproject.toml").read_text(encoding="utf-8"))
        ((name, target),) = project["project"]["entry-points"]["swarmkit.cases"].items()
        assert target == module.stem and project["tool"]["setuptools"]["py-modules"] == [module.stem]
        assert suite[name][1].name == name
        assert (module.parent / "README.md").is_file()
    cons, photo, pairs = (suite[n][1] for n in ("Cons", "Photo", "Pairs"))
    assert cons.state_labels == ("agree", "disagree") and cons.policy_kind == "bernoulli"  # paper § 3.1
    assert "stop" in pairs.action_labels and len(pairs.action_labels) == 3
    assert photo.controller.pair is None  # its local state reads nothing of the neighbours


def _robot(**fields):
    """A robot stand-in for a part called as plain Python: fields, and draws from a seeded generator."""
    rng = np.random.default_rng(0)
    me = SimpleNamespace(**fields)
    me.randint = lambda k: int(rng.integers(k))
    me.uniform = lambda: float(rng.random())
    return me


def test_consensus_senses_agreement_and_switches_to_a_sensed_opinion(suite) -> None:
    module, case = suite["Cons"]
    params = SimpleNamespace(**case.params)
    me = _robot(opinion=1, sensed=0)
    assert module.pair(me, SimpleNamespace(opinion=2), 0.5, 0.0, params) == 0b100
    assert module.local_state(me, None, params) == 0  # alone: agrees
    me.sensed = 0b010  # only neighbours of my own opinion
    assert module.local_state(me, None, params) == 0
    me.sensed = 0b110  # one of opinion 2 among them
    assert module.local_state(me, None, params) == 1
    module.act(me, 0, None, params)
    assert me.opinion == 2  # the only other opinion sensed
    me.opinion, me.sensed = 1, 0b101
    taken = set()
    for _ in range(40):
        me.opinion = 1
        module.act(me, 0, None, params)
        taken.add(me.opinion)
    assert taken == {0, 2}
    me.opinion, me.sensed = 0, 0  # alone, switching: any other opinion
    module.act(me, 0, None, params)
    assert me.opinion in (1, 2)
    me.opinion, me.sensed = 0, 0b110
    vx, vy = module.act(me, -1, None, params)  # not acting (IDLE) keeps the opinion and walks on
    assert me.opinion == 0 and math.hypot(vx, vy) == pytest.approx(case.params["speed"])


def test_phototaxis_reads_the_lamps_band_and_direction(suite) -> None:
    module, case = suite["Photo"]
    params = SimpleNamespace(**case.params)
    labels = case.state_labels

    def state(x, y, heading):
        me = _robot(x=x, y=y, cos=math.cos(heading), sin=math.sin(heading))
        return labels[module.local_state(me, None, params)]

    assert state(0.0, 2.0, -math.pi / 2) == "bright/ahead"  # facing the lamp at (0, 0)
    assert state(0.0, 2.0, math.pi / 2) == "bright/aside"
    assert state(7.0, 0.0, math.pi - 0.7) == "dim/ahead"  # 40 degrees off: inside the 45-degree cone
    assert state(7.0, 0.0, math.pi - 0.9) == "dim/aside"  # 52 degrees off
    assert state(-15.0, 0.0, 0.0) == "dark/ahead"
    assert state(-15.0, 0.0, math.pi) == "dark/aside"
    assert module.act(_robot(), 0, None, params) == (case.params["speed"], 0.0)
    assert module.act(_robot(), 1, None, params) == (0.0, case.params["turn_rate"])


def test_pairs_counts_neighbours_and_stops(suite) -> None:
    module, case = suite["Pairs"]
    params = SimpleNamespace(**case.params)
    assert [module.local_state(_robot(n_neighbours=k), None, params) for k in range(5)] == [0, 1, 2, 2, 2]
    assert module.act(_robot(), 0, None, params) == (case.params["speed"], 0.0)
    assert module.act(_robot(), 1, None, params) == (0.0, case.params["turn_rate"])
    assert module.act(_robot(), 2, None, params) == (0.0, 0.0)


# ------------------------------------------------------------------ the report, from files
def _bench(path: Path, series: str, finals: list[float]) -> None:
    import pandas as pd

    from swarmkit.evaluate.benchmark import write_benchmark

    rows = [(series, 0, r, 10, t, v * t / 10.0) for r, v in enumerate(finals) for t in (5.0, 10.0)]
    path.parent.mkdir(parents=True, exist_ok=True)
    write_benchmark(
        path, pd.DataFrame(rows, columns=["series", "policy", "run", "n_robots", "time", "fitness"])
    )


def test_the_report_computes_the_table_and_judges_the_targets(suite, tmp_path: Path) -> None:
    """Two tasks' result files, written with the real writers: the report's means, n, Welch's t, S_des
    agreement over seeds and target verdicts are those of the numbers; an absent series is "not run"."""
    from swarmkit.evaluate.stats import welch_t
    from swarmkit.steps.suite import Settings, run

    rng = np.random.default_rng(3)
    pr, rand, paper = rng.normal(0.9, 0.05, 12), rng.normal(0.5, 0.1, 20), rng.normal(0.92, 0.05, 12)
    d = tmp_path / "Pairs"
    _bench(d / "benchmark" / "pr.parquet", "PR-based", list(pr))
    _bench(d / "benchmark" / "random.parquet", "Random", list(rand))
    _bench(d / "benchmark" / "pr_paper.parquet", "PR-based (paper's method)", list(paper))
    (d / "suite").mkdir()
    for k, s in enumerate([[1], [1], [1, 2], [1], [1]]):
        (d / "suite" / f"desired_seed{k}.json").write_text(json.dumps({"desired": s}))
    (d / "desired.json").write_text(json.dumps({"desired": [1]}))
    conditions = [{"name": "P 1", "outcome": True}, {"name": "P 2.1", "outcome": False}]
    (d / "verification.json").write_text(
        json.dumps({"conditions": conditions, "static": [1], "blind_spots": [0]})
    )
    from swarmkit.policy import Policy, write_policy

    check = {"one_step_blind_spots": [0], "runs": 30, "t_min": 2.0, "chosen": "pinned", "paired_t": -4.14}
    check |= {"pinned": {"mean": 0.9, "std": 0.1, "n": 30}, "unpinned": {"mean": 0.8, "std": 0.2, "n": 30}}
    matrix = np.full((3, 3), 1 / 3)
    write_policy(
        d / "policy_pr.yaml", Policy("Pairs", matrix, {"blind_spots": [0], "blind_spot_check": check})
    )
    e = tmp_path / "Cons"
    _bench(e / "benchmark" / "pr.parquet", "PR-based", [0.6, 0.61, 0.59])
    _bench(e / "benchmark" / "random.parquet", "Random", [0.6, 0.4, 0.5])
    (e / "suite").mkdir()
    for k, s in enumerate([[0], [1], [0, 1], [0], [1]]):
        (e / "suite" / f"desired_seed{k}.json").write_text(json.dumps({"desired": s}))

    run(Settings(cases=("Pairs", "Cons")), tmp_path, tmp_path / "suite.md", json_out=tmp_path / "suite.json")
    rows = {r["case"]: r for r in json.loads((tmp_path / "suite.json").read_text())}
    p = rows["Pairs"]
    assert p["series"]["pr"]["n"] == 12 and p["series"]["random"]["n"] == 20
    assert p["series"]["pr"]["mean"] == pytest.approx(pr.mean())
    assert p["series"]["pr"]["std"] == pytest.approx(pr.std(ddof=1))
    assert p["series"]["pr"]["t_random"] == pytest.approx(welch_t(pr, rand).statistic)
    assert p["seeds_agreeing"] == 4 and p["seeds_modal"] == [1]
    assert p["table2"] == {"P 1": True, "P 2.1": False}
    assert p["blind_spot_check"] == check and rows["Cons"]["blind_spot_check"] is None
    assert p["targets"]["PR-based ≥ paper's method − 5 %"] is bool(pr.mean() >= 0.95 * paper.mean())
    assert p["targets"]["PR-based > random, Welch t > 5"] is True
    assert p["targets"]["S_des equal for ≥ 4 of 5 seeds"] is True
    assert p["targets"]["PR-based ≥ evolved − 5 %"] is None  # not run
    c = rows["Cons"]
    assert c["seeds_agreeing"] == 2 and c["targets"]["S_des equal for ≥ 4 of 5 seeds"] is False
    assert c["targets"]["PR-based > random, Welch t > 5"] is False  # t is about 2
    text = (tmp_path / "suite.md").read_text()
    assert "## Pairs:" in text and "## Cons:" in text
    assert (
        "Blind-spot check (one-step blind spots {alone}): pinned 0.900 ± 0.100, nothing pinned 0.800" in text
    )
    assert "paired t -4.1: pins kept." in text
    assert "P 2.1 **fails**" in text and "| simulation-based (the standard GA evolution) | not run |" in text
    assert "pin: false" not in text and "pin: true" not in text  # neither blind-spot variant: no row


def test_the_report_refuses_an_unknown_task(tmp_path: Path) -> None:
    from swarmkit.errors import SwarmkitError
    from swarmkit.steps.suite import Settings, run

    with pytest.raises(SwarmkitError, match="unknown case"):
        run(Settings(cases=("Nope",)), tmp_path, tmp_path / "suite.md")


# ------------------------------------------------------------------ in the engine (slow: a compile per task)
@pytest.fixture(scope="module")
def batches(suite):
    """One short batch of each new task under a random policy (seeded): name -> (case, result)."""
    from swarmkit.seeding import run_seed
    from swarmkit.sim.arenas import square
    from swarmkit.sim.engine import RunSpec, simulate

    out = {}
    for name in ("Cons", "Photo", "Pairs"):
        case = suite[name][1]
        policy = np.random.default_rng(1).random(case.policy_shape)
        if case.policy_kind == "categorical":
            policy /= policy.sum(axis=1, keepdims=True)
        runs = [
            RunSpec(
                n_robots=12, policy=policy, arena=square(10.0, "square10"), seed=run_seed(2, name, "t", r)
            )
            for r in range(2)
        ]
        out[name] = (case, simulate(case, runs, 30.0))
    return out


@pytest.mark.slow
def test_the_engine_logs_each_tasks_own_fitness_and_states(batches) -> None:
    """Photo's logged states are its bands and cone of the logged poses (up to the one step between a
    decision and the log), its F_g and Pairs' are their fitness of the logged positions, and Cons' F_g is a
    largest fraction of 12 robots that moves as the robots switch."""
    case, res = batches["Photo"]
    x, y, h, s = (
        res.log_x[:, :, :12],
        res.log_y[:, :, :12],
        res.log_heading[:, :, :12],
        res.log_state[:, :, :12],
    )
    r = np.hypot(x, y)
    lit = (r < case.params["bright_radius"]).mean(axis=2)
    np.testing.assert_allclose(res.log_fitness, lit)
    band = np.where(r < case.params["bright_radius"], 0, np.where(r < case.params["dim_radius"], 1, 2))
    aside = np.cos(h) * -x + np.sin(h) * -y <= 0.7071 * r
    assert ((s == 2 * band + aside) | (s < 0)).mean() > 0.9  # states are of the latest decision
    assert set(np.unique(s[s >= 0])) <= set(range(6))
    case, res = batches["Pairs"]
    x, y = res.log_x[:, :, :12], res.log_y[:, :, :12]
    d2 = (x[..., :, None] - x[..., None, :]) ** 2 + (y[..., :, None] - y[..., None, :]) ** 2
    np.testing.assert_allclose(res.log_fitness, ((d2 < 1.8**2).sum(axis=3) == 2).mean(axis=2))
    case, res = batches["Cons"]
    f = res.log_fitness
    assert np.all(np.isin(np.round(f * 12), np.arange(4, 13)))  # a largest of 3 groups: at least 4 of 12
    assert np.ptp(f) > 0 and res.counts.sum() > 0


# ------------------------------------------------------------------ the tiny suite through the workflow
@pytest.mark.slow
def test_the_tiny_suite_runs_end_to_end(tmp_path: Path) -> None:
    """`snakemake -j2 suite` with config/config.yaml, config/suite.yaml (its modules by absolute path: the
    run is in another folder) and config/suite-tiny.yaml, layered as from the repository root: every task
    has a row, its numbers parse, n is the config's, S_des has one entry per seed and Table 2 its verdicts."""
    from test_workflow import SNAKEMAKE, snakemake

    if SNAKEMAKE is None:
        pytest.skip("snakemake is not installed")
    suite = dict(SUITE, case_modules=[str(ROOT / m) for m in SUITE["case_modules"]])
    (tmp_path / "suite.yaml").write_text(yaml.safe_dump(suite))
    configs = [
        str(ROOT / "config" / "config.yaml"),
        str(tmp_path / "suite.yaml"),
        str(ROOT / "config" / "suite-tiny.yaml"),
    ]
    res = snakemake("-j2", "suite", "--configfile", *configs, workdir=tmp_path, budget_s=1800)
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    results = tmp_path / "results"
    rows = {r["case"]: r for r in json.loads((results / "suite.json").read_text())}
    assert list(rows) == SUITE["cases"]
    runs, randoms = TINY["benchmark"]["runs"], TINY["benchmark"]["random_policies"]
    from swarmkit.steps.optimize import BlindSpots

    pin = BlindSpots().pin  # the default: neither suite config sets it
    assert all("pin" not in c.get("optimize", {}).get("blind_spots", {}) for c in (SUITE, TINY))
    text = (results / "suite.md").read_text()
    for case, row in rows.items():
        # the config's blind-spot setting is benchmark_pr's; the suite adds the other one (suite.smk)
        other = {"unpinned"} if pin else {"pinned"}
        assert set(row["series"]) == {"pr", "paper", "evolved", "random"} | other
        for key, s in row["series"].items():
            assert s["n"] == (randoms if key == "random" else runs)
            assert math.isfinite(s["mean"]) and s["std"] >= 0
            assert key == "random" or math.isfinite(s["t_random"])
        assert all(isinstance(v, bool) for v in row["table2"].values())
        judged = row["targets"]
        assert (
            judged["PR-based > random, Welch t > 5"] is not None
            and judged["S_des equal for ≥ 4 of 5 seeds"] is not None
        )
        assert len(row["seeds"]) == 5 and 1 <= row["seeds_agreeing"] <= 5
        # seed 0 is the workflow's own ensemble (model1.pt and model1/members/, desired.members networks)
        assert row["seeds"][0] == row["desired"]
        assert set(row["table2"]) == {"P 1", "P 2.1", "P 2.2"}
        line = next(ln for ln in text.splitlines() if ln.startswith(f"| {case} |"))
        cells = [c.strip() for c in line.strip("|").split("|")]
        mean, std = (float(v) for v in re.fullmatch(r"(\S+) ± (\S+)", cells[1]).groups())
        assert mean == pytest.approx(row["series"]["pr"]["mean"], abs=5e-4)
        assert std == pytest.approx(row["series"]["pr"]["std"], abs=5e-4)
        assert cells[6] == f"{row['seeds_agreeing']} of 5"
    assert "suite.md" in (results / "index.md").read_text()
