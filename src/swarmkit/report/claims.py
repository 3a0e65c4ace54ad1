"""The paper's claims, one row each: the paper's words and numbers, ours, and the verdict from the numbers.

Why a generated report: a researcher checking the paper wants to know, claim by claim, what was reproduced —
and the answer must follow from the results on disk, not from prose written once and left to age. Each row is
built by a small pure function from measured numbers (:func:`build_rows`), so a test can feed it results that
miss a claim and check the verdict. The numbers come from :func:`swarmkit.report.collect.collect`, the rules
from :mod:`swarmkit.report.verdicts`, the Markdown from :mod:`swarmkit.report.render`.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

from swarmkit.report.verdicts import (
    NOT,
    NOT_RUN,
    PARTLY,
    REPRODUCED,
    VERDICTS,
    Judgement,
    Sample,
    at_least,
    beats,
    matches,
    reaches,
    same_set,
)

#: The series names of the benchmark tables (Figs. 7-8).
RANDOM, PR, PR_PAPER, EVOLVED = "Random", "PR-based", "PR-based (paper's method)", "Simulation-based"

#: The paper's numbers and sets (Coppola et al. 2020, sections "Results" and "Model-based analysis").
PAPER_DESIRED = {
    "A": (1, 2, 3, 4, 5),
    "B1": tuple(range(1, 16)),
    "B2": tuple(range(1, 15)),
    "C": (12, 13, *range(15, 30)),
}
PAPER_TABLE2 = {
    "A": {"P 1": False, "P 2.1": True, "P 2.2": False},
    "B1": {"P 1": True, "P 2.1": True, "P 2.2": True},
    "B2": {"P 1": True, "P 2.1": True, "P 2.2": True},
    "C": {"P 1": False, "P 2.1": True, "P 2.2": True},
}
PAPER_STATIC = {"A": (1, 2, 3, 4), "B1": (), "B2": (), "C": (0, 2, 3, 4, 6, 9, 12)}
#: "Case studies A and B1 match the policy evolved …; B2 did not match"; C "matches the performance of an
#: evolved policy". The reference numbers: evolved A ≈ 3.0 and optimised B1 ≈ 2.5 at t = 200 s (section
#: "Framework implementation with online learning", Fig. 12's caption); they are the only absolute levels of
#: F_g the paper gives in words (the others are in its plots). Each is judged for both policies the paper
#: says match (:func:`_level_rows`).
PAPER_PR_MATCHES_EVOLVED = {"A": True, "B1": True, "B2": False, "C": True}
PAPER_REFERENCE = {"A": ("evolved", 3.0), "B1": ("PR-based", 2.5)}
#: The lowest bin of Δfood ≥ −1 (case C's state s = floor(3·Δ + 15)): "S_des was only composed of states
#: where f_g ≥ −1.2069".
C_LOSS_BOUND_STATE = 12

#: Fidelity rows (docs/fidelity.md) that explain differences, per claim kind.
FIDELITY = {
    "fig4": "M2, M3, M14",
    "sdes": "M8, M8b, M10",
    "table2": "F10, F11, F17, F18",
    "fig7": "F17, F18, F19",
    "fig10": "F16",
    "fig11": "V1–V6",
    "fig12": "O1–O10",
}


@dataclass(frozen=True)
class Row:
    claim: str  # short id, e.g. "fig7-pr-vs-random"
    figure: str  # "Fig. 7", "Table 2", …
    case: str
    paper: str  # the paper's words and numbers
    ours: str
    verdict: str
    fidelity: str = ""
    reason: str = ""  # why, one line: required for "partly" and "not reproduced" (the report's summary)

    def __post_init__(self) -> None:
        if self.verdict not in VERDICTS:
            raise ValueError(f"unknown verdict {self.verdict!r}")
        if self.verdict in (PARTLY, NOT) and not self.reason:
            raise ValueError(f"claim {self.claim!r}: a verdict {self.verdict!r} needs a reason")


def judged(claim: str, figure: str, case: str, paper: str, ours: str, j: Judgement, fidelity: str) -> Row:
    """A row whose verdict and reason come from a rule of :mod:`swarmkit.report.verdicts`."""
    return Row(claim, figure, case, paper, ours, j.verdict, fidelity, j.reason)


@dataclass
class CaseResults:
    """The numbers of one case that the claims are checked against (None / empty: not available)."""

    correlations: dict[str, Sample] = field(default_factory=dict)  # VS1..VS3 -> per-run Pearson r
    desired: tuple[int, ...] | None = None
    table2: dict[str, bool] | None = None
    table2_text: dict[str, str] = field(default_factory=dict)
    static: tuple[int, ...] | None = None
    blind_spots: tuple[int, ...] = ()
    benchmark: dict[str, Sample] = field(default_factory=dict)  # series -> F_g(T)
    benchmark_duration: float | None = None
    pagerank_desired: tuple[float, float] | None = None  # total PR of S_des: training policy, optimised
    pagerank_other: tuple[float, float] | None = None
    evolution_early: dict[str, Sample] = field(default_factory=dict)  # variant -> early mean fitness per rep
    evolution_generations: int | None = None
    online: dict[str, Sample] = field(default_factory=dict)
    sim2sim: dict[tuple[str, str], Sample] = field(default_factory=dict)  # (engine, series) -> F_g(T)


def ids_text(ids: Iterable[int]) -> str:
    from swarmkit.verify.propositions import format_ids

    ids = list(ids)
    return format_ids(ids) if ids else "∅"


# ---------------------------------------------------------------------- rows
def build_rows(results: Mapping[str, CaseResults]) -> list[Row]:
    """Every claim's row for the cases in ``results`` (in its order)."""
    rows: list[Row] = []
    for case, r in results.items():
        rows += _fig4_rows(case, r, results)
        rows += _desired_rows(case, r)
        rows += _table2_rows(case, r)
        rows += _benchmark_rows(case, r)
        rows += _pagerank_rows(case, r)
        rows += _evolution_rows(case, r)
        rows += _online_rows(case, r)
        rows += _sim2sim_rows(case, r)
    return rows


def _corr_text(r: CaseResults) -> str:
    return "; ".join(f"{k} {v}" for k, v in r.correlations.items())


def _fig4_rows(case: str, r: CaseResults, everything: Mapping[str, CaseResults]) -> list[Row]:
    fid = FIDELITY["fig4"]
    if not r.correlations:
        return [
            Row(
                "fig4-positive",
                "Fig. 4",
                case,
                "a positive correlation for every validation set",
                "—",
                NOT_RUN,
                fid,
            )
        ]
    positive = [v.mean > 0 for v in r.correlations.values()]
    not_positive = [k for k, v in r.correlations.items() if not v.mean > 0]
    verdict = REPRODUCED if all(positive) else PARTLY if any(positive) else NOT
    why = "" if verdict == REPRODUCED else f"correlation ≤ 0 on {', '.join(not_positive)}"
    rows = [
        Row(
            "fig4-positive",
            "Fig. 4",
            case,
            '"In all cases, a positive correlation is achieved for the validation sets."',
            _corr_text(r),
            verdict,
            fid,
            why,
        )
    ]
    vs1 = r.correlations.get("VS1")
    if case == "C":
        others = [
            v.correlations["VS1"].mean for k, v in everything.items() if k != "C" and "VS1" in v.correlations
        ]
        if vs1 is None or not others:
            j, ours = Judgement(NOT_RUN), "—"
        else:
            lowest = min(others)
            if 0 < vs1.mean < lowest:
                j = Judgement(REPRODUCED)
            elif vs1.mean < lowest:
                j = Judgement(PARTLY, f"lower, but not positive (VS1 {vs1.mean:.3g})")
            else:
                j = Judgement(NOT, f"VS1 {vs1.mean:.3g} not below the aggregation cases' {lowest:.3g}")
            ours = f"VS1 {vs1} against ≥ {lowest:.3g} for the aggregation cases"
        rows.append(
            judged(
                "fig4-lower-C",
                "Fig. 4",
                case,
                '"The correlation is lower for case study C" (the paper: a feed-forward network misses its '
                "temporal component; ours has memory, M14)",
                ours,
                j,
                fid,
            )
        )
    elif vs1 is not None:
        rows.append(
            judged(
                "fig4-high",
                "Fig. 4",
                case,
                '"the correlation is almost maximized"',
                f"VS1 {vs1}",
                at_least(vs1.mean, 0.9, 0.7, "VS1"),
                fid,
            )
        )
    return rows


def _desired_rows(case: str, r: CaseResults) -> list[Row]:
    fid = FIDELITY["sdes"]
    paper = PAPER_DESIRED.get(case)
    if paper is None:
        return []
    if r.desired is None:
        return [Row("sdes", "Table 2", case, f"S_des = {ids_text(paper)}", "—", NOT_RUN, fid)]
    rows = [
        judged(
            "sdes",
            "Table 2",
            case,
            f"S_des = {ids_text(paper)}",
            f"S_des = {ids_text(r.desired)}",
            same_set(r.desired, paper),
            fid,
        )
    ]
    if case == "C":
        low = [s for s in r.desired if s < C_LOSS_BOUND_STATE]
        rows.append(
            Row(
                "sdes-no-loss",
                "Results, C",
                case,
                '"S_des was only composed of states where f_g ≥ −1.2069" (no state with Δfood < −1)',
                f"states with Δfood < −1 in S_des: {ids_text(low)}",
                NOT if low else REPRODUCED,
                fid,
                f"S_des holds states with Δfood < −1: {ids_text(low)}" if low else "",
            )
        )
    return rows


def _table2_rows(case: str, r: CaseResults) -> list[Row]:
    fid = FIDELITY["table2"]
    paper = PAPER_TABLE2.get(case)
    if paper is None:
        return []
    paper_text = ", ".join(f"{k} {v}" for k, v in paper.items())
    static_text = f"S_static = {ids_text(PAPER_STATIC[case])}"
    if r.table2 is None:
        return [
            Row("table2", "Table 2", case, paper_text, "—", NOT_RUN, fid),
            Row("table2-static", "Table 2", case, static_text, "—", NOT_RUN, fid),
        ]
    same = [r.table2.get(k) == v for k, v in paper.items()]
    verdict = REPRODUCED if all(same) else PARTLY if sum(same) >= 2 else NOT
    differ = [f"{k} {r.table2.get(k)} (the paper {v})" for k, v in paper.items() if r.table2.get(k) != v]
    why = "" if verdict == REPRODUCED else "differs: " + ", ".join(differ)
    parts = []
    for k in paper:
        text = r.table2_text.get(k, "")
        parts.append(f"{k} {r.table2.get(k)}" + (f" ({text})" if text and text != "-" else ""))
    ours = "; ".join(parts)
    if r.blind_spots:
        ours += f"; blind spots kept at the training policy: {ids_text(r.blind_spots)}"
    static = r.static or ()
    return [
        Row("table2", "Table 2", case, paper_text, ours, verdict, fid, why),
        # S_static (the states where the optimised policy takes no action: empty rows of H_π): judged by the
        # sets rule, as S_des
        judged(
            "table2-static",
            "Table 2",
            case,
            static_text,
            f"S_static = {ids_text(static)}",
            same_set(static, PAPER_STATIC[case]),
            fid,
        ),
    ]


def _benchmark_rows(case: str, r: CaseResults) -> list[Row]:
    fid = FIDELITY["fig7"]
    b = r.benchmark
    rows: list[Row] = []
    where = f" (F_g at T = {r.benchmark_duration:g} s)" if r.benchmark_duration else ""
    if PR in b and RANDOM in b:
        rows.append(
            judged(
                "fig7-pr-vs-random",
                "Figs. 7–8",
                case,
                "the PR-based policy outperforms the random baseline",
                f"PR-based {b[PR]}; random {b[RANDOM]}{where}",
                beats(b[PR], b[RANDOM], ("PR-based", "random")),
                fid,
            )
        )
    else:
        rows.append(
            Row(
                "fig7-pr-vs-random",
                "Figs. 7–8",
                case,
                "the PR-based policy outperforms the random baseline",
                "—",
                NOT_RUN,
                fid,
            )
        )
    if PR_PAPER in b and PR in b:
        rows.append(
            judged(
                "fig7-paper-method",
                "Figs. 7–8",
                case,
                "(ours) the paper's method: GA, every state optimised",
                f"paper's method {b[PR_PAPER]}; PR-based {b[PR]}",
                beats(b[PR_PAPER], b[RANDOM], ("the paper's method", "random"))
                if RANDOM in b
                else Judgement(NOT_RUN),
                fid,
            )
        )
    expected = PAPER_PR_MATCHES_EVOLVED.get(case)
    if expected is not None:
        words = (
            "the PR-based policy matches the evolved one"
            if expected
            else "the PR-based policy does not match the evolved one (it is greedy)"
        )
        if PR in b and EVOLVED in b:
            j = (
                matches(b[PR], b[EVOLVED], ("PR-based", "the evolved policy"))
                if expected
                else beats(b[EVOLVED], b[PR], ("the evolved policy", "PR-based"))
            )
            ours = f"PR-based {b[PR]}; evolved {b[EVOLVED]}"
        else:
            j, ours = Judgement(NOT_RUN), "no evolved policy" + (f"; PR-based {b[PR]}" if PR in b else "")
        rows.append(judged("fig7-pr-vs-evolved", "Figs. 7–8", case, words, ours, j, fid))
    rows += _level_rows(case, b, where)
    if case == "C":
        rows.append(
            Row(
                "c-benchmark-duration",
                "Results, C",
                case,
                '"evaluated with 100 simulations of 200 s"',
                f"T = {r.benchmark_duration:g} s, as the original's benchmark files (t500)"
                if r.benchmark_duration
                else "—",
                REPRODUCED if r.benchmark_duration == 200 else (PARTLY if r.benchmark_duration else NOT_RUN),
                "F19",
                f"T = {r.benchmark_duration:g} s, not the paper's 200 s"
                if r.benchmark_duration and r.benchmark_duration != 200
                else "",
            )
        )
    return rows


def _level_rows(case: str, b: Mapping[str, Sample], where: str) -> list[Row]:
    """The absolute levels of F_g the paper states (:data:`PAPER_REFERENCE`), each judged by "≈"
    (:func:`~swarmkit.report.verdicts.reaches`): the policy the paper gives the number for, and the other
    one of the two the paper says match (A: the PR-based policy ≈ the evolved 3.0; B1: the evolved policy
    ≈ the PR-based 2.5). B2 and C have no level in the paper (B2's PR-based policy does not match the
    evolved one; C's numbers are only in its plots)."""
    ref = PAPER_REFERENCE.get(case)
    if ref is None:
        return []
    fid = FIDELITY["fig7"]
    who, level = ref
    labels = {EVOLVED: "evolved", PR: "PR-based"}
    stated = EVOLVED if who == "evolved" else PR
    rows = []
    for series in (stated, PR if stated == EVOLVED else EVOLVED):
        label = labels[series]
        if series == stated:
            words = f"{who} policy: F_g ≈ {level:g} at t = 200 s (Fig. 12's caption)"
        else:
            words = f"{label} ≈ {who} ≈ {level:g} (the paper: the two match)"
        other = stated if series != stated else None
        note = f" (no {labels[other]} policy)" if other is not None and other not in b else ""
        if series in b:
            ours, j = f"{series} {b[series]}{where}{note}", reaches(b[series], level, label)
        else:
            ours, j = "—", Judgement(NOT_RUN)
        claim = "fig8-evolved-level" if series == EVOLVED else "fig8-pr-level"
        rows.append(judged(claim, "Fig. 8", case, words, ours, j, fid))
    return rows


def _pagerank_rows(case: str, r: CaseResults) -> list[Row]:
    fid = FIDELITY["fig10"]
    words = (
        '"the likelihood for states in S_des increases while the likelihood of the other states decreases"'
    )
    if r.pagerank_desired is None or r.pagerank_other is None:
        return [Row("fig10", "Fig. 10", case, words, "—", NOT_RUN, fid)]
    (d0, d1), (o0, o1) = r.pagerank_desired, r.pagerank_other
    up, down = d1 > d0, o1 < o0
    verdict = REPRODUCED if up and down else PARTLY if up else NOT
    why = {
        PARTLY: "S_des rises, but the other states do not fall",
        NOT: "the PageRank of S_des does not rise",
    }
    ours = f"PageRank of S_des {d0:.3f} → {d1:.3f}; of the other states {o0:.3f} → {o1:.3f}"
    return [Row("fig10", "Fig. 10", case, words, ours, verdict, fid, why.get(verdict, ""))]


def _evolution_rows(case: str, r: CaseResults) -> list[Row]:
    fid = FIDELITY["fig11"]
    words = "the model-based evolution approaches the optimum more quickly, most in the early stages"
    e = r.evolution_early
    if "standard" not in e or "model-based" not in e:
        return [Row("fig11", "Fig. 11", case, words, "—", NOT_RUN, fid)]
    ours = (
        f"mean population fitness, first {r.evolution_generations} generations, per rep: model-based "
        f"{e['model-based']}; standard {e['standard']}"
    )
    j = beats(e["model-based"], e["standard"], ("model-based", "standard"))
    return [judged("fig11", "Fig. 11", case, words, ours, j, fid)]


#: The online optimisers the report judges: the paper's claims with the paper's method (10 Nelder-Mead
#: iterations), and the same claims, as ours, with the exact method (docs/online.md).
ONLINE_METHODS = (("nelder-mead", "fig12", ""), ("exact", "fig12-exact", "(ours) with the exact optimiser: "))


def _online_rows(case: str, r: CaseResults) -> list[Row]:
    if case not in ("A", "B1"):
        return []
    fid = FIDELITY["fig12"]
    rows: list[Row] = []
    for method, claim, prefix in ONLINE_METHODS:
        o = {k.split(" ", 1)[1]: v for k, v in r.online.items() if k.split(" ", 1)[0] == method}
        words = prefix + "online learning: F_g rises as the models fill"
        variants = [v for v in ("local", "shared") if f"{v} first" in o and f"{v} last" in o]
        if not variants:
            rows.append(Row(claim, "Fig. 12", case, words, f"no {method} online runs", NOT_RUN, fid))
            continue
        ours = "; ".join(f"{v}: first 50 s {o[v + ' first']}, last 50 s {o[v + ' last']}" for v in variants)
        rank = {NOT: 0, PARTLY: 1, REPRODUCED: 2}
        each = [beats(o[v + " last"], o[v + " first"], (f"{v}: last 50 s", "first 50 s")) for v in variants]
        rises = min(each, key=lambda j: rank[j.verdict], default=Judgement(NOT_RUN))
        rows.append(judged(claim, "Fig. 12", case, words, ours, rises, fid))
        if case == "A" and len(variants) == 2:
            ours = f"last 50 s: shared {o['shared last']}; local {o['local last']}"
            j = beats(o["shared last"], o["local last"], ("shared", "local"))
            words = prefix + "the shared model beats the local one"
            rows.append(judged(claim + "-shared", "Fig. 12", case, words, ours, j, fid))
    return rows


def _sim2sim_rows(case: str, r: CaseResults) -> list[Row]:
    """Ours, beyond the paper: does the PR-based policy still beat random under the pymunk physics (VS4)?"""
    words = "(ours) sim-to-sim: under a second physics (pymunk, rigid discs) PR-based still beats random"
    pr, rnd = r.sim2sim.get(("pymunk", PR)), r.sim2sim.get(("pymunk", RANDOM))
    rows = []
    if "VS4" in r.correlations:
        vs4 = r.correlations["VS4"].mean
        rows.append(
            Row(
                "vs4-correlation",
                "Fig. 4",
                case,
                "(ours) Model 1 on VS4: the training set's settings simulated by pymunk",
                f"VS4 {r.correlations['VS4']}",
                REPRODUCED if vs4 > 0 else NOT,
                "E1–E10",
                "" if vs4 > 0 else f"VS4 correlation {vs4:.3g} ≤ 0",
            )
        )
    if pr is None or rnd is None:
        return rows + [Row("sim2sim", "sim-to-sim", case, words, "—", NOT_RUN, "E1–E10")]
    numba = r.sim2sim.get(("numba", PR))
    ours = f"pymunk: PR-based {pr}; random {rnd}" + (f" (numba PR-based {numba})" if numba else "")
    j = beats(pr, rnd, ("pymunk PR-based", "random"))
    return rows + [judged("sim2sim", "sim-to-sim", case, words, ours, j, "E1–E10")]


# ---------------------------------------------------------------------- the report
