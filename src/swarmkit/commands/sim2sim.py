"""``swarmkit sim2sim``: the sim-to-sim table (CSV) and box plot of one case from benchmark tables of
both engines (``swarmkit benchmark --engine numba|pymunk``; the engine is read from each file), or with
``--combine`` the tables of several cases in one CSV."""

from __future__ import annotations

import argparse
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "inputs", nargs="+", type=Path, metavar="FILE", help="benchmark Parquet files (--combine: tables)"
    )
    parser.add_argument("--case", default=None, help="case-study name (required unless --combine)")
    parser.add_argument("--out", required=True, type=Path, help="output CSV table")
    parser.add_argument(
        "--figure", type=Path, default=None, help="also draw the box plot here (path without extension)"
    )
    parser.add_argument(
        "--combine", action="store_true", help="concatenate sim-to-sim tables (CSV) of several cases"
    )


def run(args: argparse.Namespace) -> int:
    from swarmkit.errors import SwarmkitError
    from swarmkit.steps import sim2sim as step

    if args.combine:
        if args.figure is not None:
            raise SwarmkitError("sim2sim --combine: --figure applies to one case's benchmark files only")
        step.run_combine(args.inputs, args.out)
        return 0
    if not args.case:
        raise SwarmkitError("sim2sim: --case is required (or --combine for tables of several cases)")
    for path in step.run_case(args.case, args.inputs, args.out, args.figure)[1:]:
        print(path)
    return 0
