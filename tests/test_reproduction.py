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
        "fig8-pr-level",
        "fig8-evolved-level",
        "table2-static",
        "fig10",
        "fig11",
    ):
        assert rows[claim].verdict == verdicts.REPRODUCED, claim
        assert rows[claim].reason == "", claim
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
        "fig8-pr-level",
        "fig10",
        "fig11",
    ):
        assert rows[claim].verdict == verdicts.NOT, claim


def test_partly_when_only_the_direction_holds():
    r = good_b1()
    r.benchmark[claims.PR] = s(1.9, 0.3)  # above random, 76 % of the paper's 2.5
    r.desired = tuple(range(1, 15))  # Jaccard 14/15
    rows = by_claim(build_rows({"B1": r}), "B1")
    assert rows["fig8-pr-level"].verdict == verdicts.PARTLY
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


# ---------------------------------------------------------------------- the stricter rules (issue 23)
def test_s_static_is_judged_by_the_sets_rule_as_s_des():
    def static_row(case, static):
        r = CaseResults(table2=dict(claims.PAPER_TABLE2[case]), static=static)
        return by_claim(build_rows({case: r}), case)["table2-static"]

    assert static_row("A", (1, 2, 3, 4)).verdict == verdicts.REPRODUCED  # strict match
    superset = static_row("A", (1, 2, 3, 4, 5))  # ours a superset of the paper's: Jaccard 4/5, not inclusion
    assert superset.verdict == verdicts.PARTLY
    assert "Jaccard 0.8" in superset.reason and "adds {5}" in superset.reason
    disjoint = static_row("C", (1, 5))  # no state in common with {0,2,3,4,6,9,12}
    assert disjoint.verdict == verdicts.NOT and "Jaccard 0" in disjoint.reason
    assert static_row("C", (6,)).verdict == verdicts.NOT  # ours in the full run: 1/7
    assert static_row("B1", ()).verdict == verdicts.REPRODUCED  # ∅ = ∅
    # the same rule as S_des: ours {1-4} against the paper's S_des {1-5} is the same overlap (Jaccard 0.8)
    sdes = by_claim(build_rows({"A": CaseResults(desired=(1, 2, 3, 4))}), "A")["sdes"]
    assert sdes.verdict == superset.verdict == verdicts.PARTLY and "Jaccard 0.8" in sdes.reason
    assert by_claim(build_rows({"A": CaseResults()}), "A")["table2-static"].verdict == verdicts.NOT_RUN


def test_every_stated_level_is_judged_for_both_policies_that_match():
    r = good_b1()
    rows = by_claim(build_rows({"B1": r}), "B1")
    assert "2.5" in rows["fig8-pr-level"].paper and "2.5" in rows["fig8-evolved-level"].paper
    a = by_claim(build_rows({"A": good_b1()}), "A")
    assert "3" in a["fig8-evolved-level"].paper and "3" in a["fig8-pr-level"].paper
    # B2 and C state no level
    assert not {"fig8-pr-level", "fig8-evolved-level"} & set(by_claim(build_rows({"B2": r}), "B2"))
    # B1's evolved policy without evolutions: not run (the PR-based row is still judged)
    del r.benchmark[claims.EVOLVED]
    rows = by_claim(build_rows({"B1": r}), "B1")
    assert rows["fig8-evolved-level"].verdict == verdicts.NOT_RUN
    assert rows["fig8-pr-level"].verdict == verdicts.REPRODUCED


@pytest.mark.parametrize(
    ("evolved", "verdict", "words"),
    [
        (2.5, verdicts.REPRODUCED, ""),  # on the level
        (2.26, verdicts.REPRODUCED, ""),  # −9.6 %: inside ±10 %
        (2.74, verdicts.REPRODUCED, ""),  # +9.6 %
        (2.2, verdicts.PARTLY, "12 % below the paper's 2.5"),  # outside ±10 %, within −25 %
        (1.88, verdicts.PARTLY, "25 % below"),  # the full run's evolved B1: 75.2 % of 2.5
        (1.8, verdicts.NOT, "28 % below"),
        (3.0, verdicts.PARTLY, "20 % above the paper's 2.5"),  # ≈ is two-sided
    ],
)
def test_a_level_is_judged_by_one_two_sided_tolerance(evolved, verdict, words):
    r = good_b1()
    r.benchmark[claims.EVOLVED] = s(evolved, 0.2)
    row = by_claim(build_rows({"B1": r}), "B1")["fig8-evolved-level"]
    assert row.verdict == verdict
    assert words in row.reason and (bool(row.reason) == (verdict != verdicts.REPRODUCED))


@pytest.mark.parametrize(
    ("pr", "verdict", "words"),
    [
        (2.44, verdicts.PARTLY, "30 % above the evolved policy (2.44 vs 1.88)"),  # far above a weak evolved
        (2.0, verdicts.REPRODUCED, ""),  # +6 %: close
        (1.88, verdicts.REPRODUCED, ""),
        (1.75, verdicts.REPRODUCED, ""),  # −7 %
        (1.6, verdicts.PARTLY, "15 % below the evolved policy"),
        (1.3, verdicts.NOT, "31 % below"),
    ],
)
def test_matches_is_judged_both_ways(pr, verdict, words):
    r = good_b1()
    r.benchmark[claims.PR] = s(pr, 0.33)
    r.benchmark[claims.EVOLVED] = s(1.88, 0.19)
    row = by_claim(build_rows({"B1": r}), "B1")["fig7-pr-vs-evolved"]
    assert row.verdict == verdict
    assert words in row.reason and (bool(row.reason) == (verdict != verdicts.REPRODUCED))


def test_partly_and_not_reproduced_need_a_reason():
    with pytest.raises(ValueError, match="needs a reason"):
        claims.Row("x", "Fig. 1", "A", "paper", "ours", verdicts.PARTLY)
    with pytest.raises(ValueError, match="needs a reason"):
        verdicts.Judgement(verdicts.NOT)
    claims.Row("x", "Fig. 1", "A", "paper", "ours", verdicts.NOT_RUN)  # no reason needed


def test_the_summary_lists_every_claim_short_of_reproduced_with_its_reason():
    r = good_b1()
    r.benchmark[claims.EVOLVED] = s(1.88, 0.19)  # PR-based 2.44: 30 % above; evolved 25 % below 2.5
    r.desired = (6,)  # not reproduced
    rows = build_rows({"B1": r})
    short = [row for row in rows if row.verdict in (verdicts.PARTLY, verdicts.NOT)]
    assert {row.claim for row in short} == {"sdes", "fig7-pr-vs-evolved", "fig8-evolved-level"}
    text = render(rows)
    summary = text.split("## Case")[0]  # above the first table
    assert "Short of reproduced, and why:" in summary
    items = [line for line in summary.splitlines() if line.startswith("- **")]
    assert len(items) == len(short)
    assert items[0].startswith("- **not reproduced** — B1 (Table 2): S_des = {1-15} — Jaccard")
    for row in short:
        assert any(row.reason in item and row.paper in item for item in items), row.claim
    assert "30 % above the evolved policy (2.44 vs 1.88)" in summary
    # nothing short of reproduced: said so, and no list
    good = render(build_rows({"B1": good_b1()}))
    assert "Every claim judged is reproduced." in good and "Short of reproduced" not in good
