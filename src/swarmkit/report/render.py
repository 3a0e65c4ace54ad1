"""The reproduction report as Markdown: a summary (the counts, then every claim short of reproduced with its
reason), one table per case, the verdict rules."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from swarmkit.report.claims import Row
from swarmkit.report.verdicts import NOT, PARTLY, RULES, VERDICTS


def shortfalls(rows: Sequence[Row]) -> list[str]:
    """One Markdown list item per claim judged partly or not reproduced (not reproduced first), with its
    reason."""
    order = {NOT: 0, PARTLY: 1}
    short = sorted((r for r in rows if r.verdict in order), key=lambda r: order[r.verdict])
    return [f"- **{r.verdict}** — {r.case} ({r.figure}): {r.paper} — {r.reason}" for r in short]


def render(
    rows: Sequence[Row],
    *,
    header: Mapping[str, Any] | None = None,
    others: Mapping[str, Sequence[tuple[str, str]]] | None = None,
) -> str:
    """The Markdown report: a summary (the counts; every claim judged partly or not reproduced, with its
    reason), one table per case, the results of the cases that are not in the paper (``others``: case ->
    :func:`swarmkit.report.results.results_summary`), the verdict rules."""
    from swarmkit.report.results import render_results

    lines = ["# Reproduction report: Coppola et al. (2020)", ""]
    for k, v in (header or {}).items():
        lines.append(f"- {k}: {v}")
    if header:
        lines.append("")
    counts = {v: sum(r.verdict == v for r in rows) for v in VERDICTS}
    if rows or not others:
        lines += [
            "Verdicts: "
            + ", ".join(f"**{n}** {v}" for v, n in counts.items() if n)
            + f" (of {len(rows)} claims).",
            "",
        ]
        short = shortfalls(rows)
        if short:
            lines += ["Short of reproduced, and why:", "", *short, ""]
        elif any(r.verdict == v for r in rows for v in VERDICTS[:3]):
            lines += ["Every claim judged is reproduced.", ""]
    if others:
        lines += [
            f"Not case studies of the paper, so with results and no verdicts: {', '.join(others)}.",
            "",
        ]
    lines += [
        "Differences are explained by the rows of `docs/fidelity.md` named in the last column; the design "
        "choices behind the PR-based policy are in `docs/optimisation.md`.",
        "",
    ]
    for case in dict.fromkeys(r.case for r in rows):
        lines += [
            f"## Case {case}",
            "",
            "| figure | the paper | ours | verdict | fidelity |",
            "|---|---|---|---|---|",
        ]
        for r in rows:
            if r.case == case:
                cells = [r.figure, r.paper, r.ours, f"**{r.verdict}**", r.fidelity]
                lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
        lines.append("")
    for case, results in (others or {}).items():
        lines += render_results(case, results)
    lines += ["## How verdicts are decided", ""] + [f"- {rule}" for rule in RULES] + [""]
    return "\n".join(lines)
