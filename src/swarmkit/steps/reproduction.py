"""The ``reproduction`` step: results/reproduction.md, every claim of the paper with ours beside it and a
verdict computed from the numbers (docs/reproduction.md). The claims and verdicts are
the claims of :mod:`swarmkit.report.claims`; this module writes the report."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from swarmkit.settings import setting

if TYPE_CHECKING:
    from swarmkit.report.claims import Row

Path_ = str | os.PathLike[str]


@dataclass(frozen=True)
class Settings:
    cases: tuple[str, ...] | None = setting(None, "case studies (None: every registered one)")


def run(
    settings: Settings,
    results: Path_,
    out: Path_,
    *,
    header: Mapping[str, Any] | None = None,
    json_out: Path_ | None = None,
) -> list[Row]:
    """The report of ``settings.cases`` (checked against the registered cases) from the results folder."""
    from swarmkit.cases import CASES
    from swarmkit.errors import SwarmkitError

    cases = list(settings.cases or CASES)
    unknown = [c for c in cases if c not in CASES]
    if unknown:
        raise SwarmkitError(f"unknown case(s) {', '.join(unknown)}; expected some of {', '.join(CASES)}")
    return write_report(results, out, cases=cases, header=header, json_out=json_out)


def write_report(
    results_dir: Path_,
    out: Path_,
    *,
    cases: Sequence[str],
    header: Mapping[str, Any] | None = None,
    json_out: Path_ | None = None,
) -> list[Row]:
    """Read the results, judge every claim of the paper's cases, summarise the others' results, write
    Markdown (and JSON: the claims' rows) atomically; the rows."""
    import json

    from swarmkit.atomic import atomic_write_text
    from swarmkit.report.claims import build_rows
    from swarmkit.report.collect import collect
    from swarmkit.report.render import render
    from swarmkit.report.results import is_paper_case, results_summary

    results = collect(results_dir, cases)
    rows = build_rows({c: r for c, r in results.items() if is_paper_case(c)})
    others = {c: results_summary(r) for c, r in results.items() if not is_paper_case(c)}
    text = render(rows, header=header, others=others)
    atomic_write_text(out, text)
    if json_out is not None:
        payload = [r.__dict__ for r in rows]
        atomic_write_text(json_out, json.dumps(payload, indent=2, ensure_ascii=False) + "\n")
    return rows
