"""``swarmkit reproduction``: the reproduction report, one row per claim of the paper with a verdict."""

from __future__ import annotations

import argparse

from swarmkit.settings import add_settings_arguments, settings_from_args
from swarmkit.steps.reproduction import Settings


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--results", default="results", help="results folder (default: results)")
    add_settings_arguments(parser, Settings)
    parser.add_argument("--out", default=None, help="output Markdown (default: RESULTS/reproduction.md)")
    parser.add_argument("--json-out", default=None, help="optional JSON copy of the rows")
    parser.add_argument(
        "--header",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="a line for the report's header, e.g. 'command=snakemake -j2 standalone' (repeatable)",
    )


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from swarmkit.errors import SwarmkitError
    from swarmkit.report.verdicts import VERDICTS
    from swarmkit.steps import reproduction as step

    header = {}
    for item in args.header:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise SwarmkitError(f"--header {item!r}: expected KEY=VALUE")
        header[key] = value
    out = Path(args.out) if args.out else Path(args.results) / "reproduction.md"
    rows = step.run(
        settings_from_args(Settings, args), args.results, out, header=header, json_out=args.json_out
    )
    counts = ", ".join(f"{sum(r.verdict == v for r in rows)} {v}" for v in VERDICTS)
    print(f"reproduction: {len(rows)} claims ({counts}) -> {out}")
    return 0
