"""The reproduction report: verdicts follow from the numbers, absent results are "not run", and the file
reader picks the numbers from a results folder."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from swarmkit.errors import SwarmkitError
from swarmkit.evaluate.benchmark import write_benchmark
from swarmkit.report import claims, verdicts
from swarmkit.report.claims import CaseResults, build_rows
from swarmkit.report.collect import collect
from swarmkit.report.render import render
from swarmkit.report.verdicts import Sample


def s(mean, std=0.1, n=100):
    return Sample(mean, std, n)


def by_claim(rows, case):
    return {r.claim: r for r in rows if r.case == case}


def good_b1() -> CaseResults:
    return CaseResults(
        correlations={"VS1": s(0.98), "VS2": s(0.87), "VS3": s(0.98)},
        desired=tuple(range(1, 16)),
        table2={"P 1": True, "P 2.1": True, "P 2.2": True},
        static=(),
        benchmark={
            claims.RANDOM: s(1.14),
            claims.PR: s(2.44, 0.33),
            claims.PR_PAPER: s(1.47),
            claims.EVOLVED: s(2.3),
        },
        benchmark_duration=200.0,
        pagerank_desired=(0.4, 0.7),
        pagerank_other=(0.6, 0.3),
        evolution_early={"standard": s(1.5, 0.05, 3), "model-based": s(2.0, 0.05, 3)},
        evolution_generations=30,
    )


def test_results_that_meet_every_claim_are_reproduced():
    rows = by_claim(build_rows({"B1": good_b1()}), "B1")
    for claim in (
        "fig4-positive",
        "fig4-high",
        "sdes",
        "table2",
        "fig7-pr-vs-random",
        "fig7-pr-vs-evolved",
        "fig8-PR-based-level",
        "fig10",
        "fig11",
    ):
        assert rows[claim].verdict == verdicts.REPRODUCED, claim
    assert rows["fig12"].verdict == verdicts.NOT_RUN


def test_results_that_miss_claims_are_not_reproduced():
    bad = good_b1()
    bad.benchmark[claims.PR] = s(1.0, 0.1)  # below random and far below the paper's 2.5
    bad.desired = (6,)
    bad.table2 = {"P 1": False, "P 2.1": False, "P 2.2": True}
    bad.pagerank_desired = (0.4, 0.3)
    bad.evolution_early = {"standard": s(2.0, 0.05, 3), "model-based": s(1.5, 0.05, 3)}
    rows = by_claim(build_rows({"B1": bad}), "B1")
    for claim in (
        "sdes",
        "table2",
        "fig7-pr-vs-random",
        "fig7-pr-vs-evolved",
        "fig8-PR-based-level",
        "fig10",
        "fig11",
    ):
        assert rows[claim].verdict == verdicts.NOT, claim


def test_partly_when_only_the_direction_holds():
    r = good_b1()
    r.benchmark[claims.PR] = s(1.9, 0.3)  # above random, 76 % of the paper's 2.5
    r.desired = tuple(range(1, 15))  # Jaccard 14/15
    rows = by_claim(build_rows({"B1": r}), "B1")
    assert rows["fig8-PR-based-level"].verdict == verdicts.PARTLY
    assert rows["sdes"].verdict == verdicts.PARTLY
    assert rows["fig7-pr-vs-random"].verdict == verdicts.REPRODUCED


def test_absent_results_are_not_run():
    rows = build_rows({"A": CaseResults()})
    assert {r.verdict for r in rows} == {verdicts.NOT_RUN}


def test_case_c_loss_states_and_lower_correlation():
    c = CaseResults(correlations={"VS1": s(0.36)}, desired=(1, 12, 15, 18), benchmark_duration=500.0)
    a = CaseResults(correlations={"VS1": s(0.97)})
    rows = by_claim(build_rows({"A": a, "C": c}), "C")
    assert rows["sdes-no-loss"].verdict == verdicts.NOT  # state 1 is a big loss
    assert rows["fig4-lower-C"].verdict == verdicts.REPRODUCED
    assert rows["c-benchmark-duration"].verdict == verdicts.PARTLY
    c.desired = (12, 15, 16, *range(18, 30))
    assert by_claim(build_rows({"C": c}), "C")["sdes-no-loss"].verdict == verdicts.REPRODUCED


def test_b2_claim_is_that_pr_does_not_match_evolved():
    r = good_b1()
    r.benchmark = {claims.RANDOM: s(1.2), claims.PR: s(1.9, 0.4), claims.EVOLVED: s(2.6, 0.3)}
    assert by_claim(build_rows({"B2": r}), "B2")["fig7-pr-vs-evolved"].verdict == verdicts.REPRODUCED
    r.benchmark[claims.PR] = s(2.7, 0.3)
    assert by_claim(build_rows({"B2": r}), "B2")["fig7-pr-vs-evolved"].verdict == verdicts.NOT


def test_welch_t():
    assert verdicts.welch_t(Sample(2.0, 0.0, 5), Sample(1.0, 0.0, 5)) == np.inf
    assert verdicts.welch_t(Sample(1.1, 1.0, 100), Sample(1.0, 1.0, 100)) == pytest.approx(
        0.1 / np.sqrt(0.02)
    )


def test_markdown_has_one_table_per_case_and_the_rules():
    text = render(build_rows({"B1": good_b1(), "C": CaseResults()}), header={"root seed": 2020})
    assert "## Case B1" in text and "## Case C" in text and "- root seed: 2020" in text
    assert text.count("| figure | the paper | ours | verdict | fidelity |") == 2
    assert "## How verdicts are decided" in text


def test_collect_reads_a_results_folder(tmp_path):
    d = tmp_path / "B1"
    (d / "model1").mkdir(parents=True)
    (d / "benchmark").mkdir()
    (d / "model1" / "model1.json").write_text(
        json.dumps({"metrics": {"VS1": {"mean": 0.9, "std": 0.1, "n_runs": 10}}})
    )
    (d / "desired.json").write_text(json.dumps({"case": "B1", "desired": [1, 2]}))
    (d / "verification.json").write_text(
        json.dumps(
            {
                "conditions": [{"name": n, "outcome": True, "text": "-"} for n in ("P 1", "P 2.1", "P 2.2")],
                "static": [],
                "blind_spots": [0],
            }
        )
    )
    times = np.array([0.5, 1.0], dtype=np.float32)
    table = pd.DataFrame(
        {
            "series": "PR-based",
            "policy": np.zeros(6, dtype=np.int32),
            "run": np.repeat(np.arange(3, dtype=np.int32), 2),
            "n_robots": np.int16(30),
            "time": np.tile(times, 3),
            "fitness": [0.0, 2.0, 0.0, 3.0, 0.0, 4.0],
        }
    )
    write_benchmark(d / "benchmark" / "pr.parquet", table)
    # the same series under the pymunk engine (sim-to-sim) must not stand in for the numba benchmark
    write_benchmark(d / "benchmark" / "pymunk_pr.parquet", table.assign(fitness=table["fitness"] * 10))
    got = collect(tmp_path, ["B1"])["B1"]
    assert got.correlations["VS1"] == Sample(0.9, 0.1, 10)
    assert got.desired == (1, 2) and got.blind_spots == (0,)
    assert got.benchmark["PR-based"].mean == pytest.approx(3.0) and got.benchmark["PR-based"].n == 3
    assert got.benchmark_duration == 1.0
    with pytest.raises(SwarmkitError, match="does not exist"):
        collect(tmp_path / "missing", ["B1"])


def test_sim2sim_rows_follow_the_pymunk_numbers():
    r = CaseResults(
        correlations={"VS1": s(0.98), "VS4": s(0.97)},
        sim2sim={("pymunk", claims.PR): s(3.0, 0.4), ("pymunk", claims.RANDOM): s(1.2, 0.2)},
    )
    rows = by_claim(build_rows({"A": r}), "A")
    assert rows["sim2sim"].verdict == verdicts.REPRODUCED
    assert rows["vs4-correlation"].verdict == verdicts.REPRODUCED
    r.sim2sim[("pymunk", claims.PR)] = s(1.0, 0.4)
    assert by_claim(build_rows({"A": r}), "A")["sim2sim"].verdict == verdicts.NOT
    assert by_claim(build_rows({"A": CaseResults()}), "A")["sim2sim"].verdict == verdicts.NOT_RUN
