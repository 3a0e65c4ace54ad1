"""``swarmkit sim2sim``: the sim-to-sim table (CSV) and box plot of one case from benchmark tables of
both engines (``swarmkit benchmark --engine numba|pymunk``; the engine is read from each file)."""

from __future__ import annotations

import argparse
from pathlib import Path

NAME = "sim2sim"
HELP = "sim-to-sim table (CSV) and box plot: the same policies' final fitness under numba and pymunk"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("inputs", nargs="+", type=Path, metavar="BENCHMARK", help="benchmark Parquet files")
    parser.add_argument("--case", required=True, help="case-study name")
    parser.add_argument("--out", required=True, type=Path, help="output CSV table")
    parser.add_argument(
        "--figure", type=Path, default=None, help="also draw the box plot here (path without extension)"
    )


def run(args: argparse.Namespace) -> int:
    from swarmkit.sim2sim import sim2sim_table, write_sim2sim

    write_sim2sim(args.out, sim2sim_table(args.case, args.inputs))
    if args.figure is not None:
        from swarmkit.plots.sim2sim import plot_sim2sim_box

        for path in plot_sim2sim_box(args.inputs, case=args.case, out=args.figure):
            print(path)
    return 0
