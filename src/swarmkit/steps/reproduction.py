"""The ``reproduction`` step: results/reproduction.md, every claim of the paper with ours beside it and a
verdict computed from the numbers (docs/reproduction.md). The claims and verdicts are
the claims of :mod:`swarmkit.report.claims`; this module writes the report."""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from swarmkit.cli_steps import Arg, Call, StepCommand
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


def _call(step: Callable[..., list[Row]], c: Call) -> list[Row]:
    from pathlib import Path

    from swarmkit.errors import SwarmkitError

    header = {}
    for item in c.extra["header"]:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise SwarmkitError(f"--header {item!r}: expected KEY=VALUE")
        header[key] = value
    out = Path(c.extra["out"]) if c.extra["out"] else Path(c.extra["results"]) / "reproduction.md"
    return step(c.settings, c.extra["results"], out, header=header, json_out=c.extra["json_out"])


def _report(rows: list[Row], c: Call) -> str:
    from pathlib import Path

    from swarmkit.report.verdicts import VERDICTS

    out = Path(c.extra["out"]) if c.extra["out"] else Path(c.extra["results"]) / "reproduction.md"
    counts = ", ".join(f"{sum(r.verdict == v for r in rows)} {v}" for v in VERDICTS)
    return f"reproduction: {len(rows)} claims ({counts}) -> {out}"


#: ``swarmkit reproduction`` (swarmkit.cli_steps).
CLI = StepCommand(
    run,
    Settings,
    extra=(
        Arg(("--results",), "results folder (default: results)", default="results"),
        Arg(("--out",), "output Markdown (default: RESULTS/reproduction.md)"),
        Arg(("--json-out",), "optional JSON copy of the rows"),
        Arg(
            ("--header",),
            "a line for the report's header, e.g. 'command=snakemake -j2 standalone' (repeatable)",
            action="append",
            default=[],
            metavar="KEY=VALUE",
        ),
    ),
    call=_call,
    report=_report,
)
