"""The results of a case study that is not in the paper: the same numbers as the claims, without verdicts.

The reproduction report judges the paper's claims, and the paper makes claims only about its four case
studies (:data:`PAPER_CASES`); for any other case (a case module of a user's own, docs/design.md "How to
add a case study") there is nothing to reproduce, so the report lists what was measured: Model 1's
correlations, S_des, Table 2's conditions on the optimised policy, the benchmark series, the PageRank of
S_des, the evolutions, online learning and the sim-to-sim series, each where it exists.
"""

from __future__ import annotations

from collections.abc import Sequence

from swarmkit.report.claims import CaseResults, ids_text

#: The paper's case studies, the only ones whose claims the report judges (Coppola et al. 2020, section
#: "Case studies").
PAPER_CASES = ("A", "B1", "B2", "C")


def is_paper_case(case: str) -> bool:
    return case in PAPER_CASES


def results_summary(r: CaseResults) -> list[tuple[str, str]]:
    """``(what, ours)`` lines of one case's measured results; absent results are left out."""
    out: list[tuple[str, str]] = []
    if r.correlations:
        text = "; ".join(f"{k} {v}" for k, v in r.correlations.items())
        out.append(("Model 1: correlation of predicted and real F_g per validation set (Fig. 4)", text))
    if r.desired is not None:
        out.append(("desired states S_des", ids_text(r.desired)))
    if r.table2 is not None:
        parts = [f"{k} {v}" for k, v in r.table2.items()]
        text = "; ".join(parts) + f"; S_static = {ids_text(r.static or ())}"
        if r.blind_spots:
            text += f"; blind spots kept at the training policy: {ids_text(r.blind_spots)}"
        out.append(("Table 2 on the PR-optimised policy", text))
    if r.benchmark:
        where = f" (F_g at T = {r.benchmark_duration:g} s)" if r.benchmark_duration else ""
        text = "; ".join(f"{series} {sample}" for series, sample in r.benchmark.items()) + where
        out.append(("benchmarks (Figs. 7-8)", text))
    if r.pagerank_desired is not None and r.pagerank_other is not None:
        (d0, d1), (o0, o1) = r.pagerank_desired, r.pagerank_other
        text = f"PageRank of S_des {d0:.3f} → {d1:.3f}; of the other states {o0:.3f} → {o1:.3f}"
        out.append(("PageRank, training policy → optimised (Figs. 9-10)", text))
    if r.evolution_early:
        text = "; ".join(f"{v} {s}" for v, s in r.evolution_early.items())
        what = f"evolutions: mean population fitness, first {r.evolution_generations} generations"
        out.append((what, text))
    if r.online:
        out.append(("online learning (Fig. 12)", "; ".join(f"{k} {v}" for k, v in r.online.items())))
    if r.sim2sim:
        text = "; ".join(f"{e}: {s} {v}" for (e, s), v in r.sim2sim.items())
        out.append(("sim-to-sim, F_g(T) per engine and series", text))
    return out


def render_results(case: str, lines: Sequence[tuple[str, str]]) -> list[str]:
    """The Markdown section of a case that is not in the paper."""
    out = [
        f"## Case {case}",
        "",
        "Not a case study of the paper: its results, with no claim to check.",
        "",
    ]
    if not lines:
        return out + ["No results found.", ""]
    out += ["| result | ours |", "|---|---|"]
    out += ["| " + " | ".join(c.replace("|", "\\|") for c in line) + " |" for line in lines]
    return out + [""]


__all__ = ["PAPER_CASES", "is_paper_case", "render_results", "results_summary"]
