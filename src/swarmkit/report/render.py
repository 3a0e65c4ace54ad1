"""The reproduction report as Markdown: a summary count, one table per case, the verdict rules."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from swarmkit.report.claims import Row
from swarmkit.report.verdicts import RULES, VERDICTS


def render(
    rows: Sequence[Row],
    *,
    header: Mapping[str, Any] | None = None,
    others: Mapping[str, Sequence[tuple[str, str]]] | None = None,
) -> str:
    """The Markdown report: a summary count, one table per case, the results of the cases that are not in the
    paper (``others``: case -> :func:`swarmkit.report.results.results_summary`), the verdict rules."""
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
