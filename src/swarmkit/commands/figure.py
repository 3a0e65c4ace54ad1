"""``swarmkit figure <name> --case B1 --out results/B1/figures/fig4 INPUT...``: draw one paper figure.

``<name>`` is one of :data:`swarmkit.plots.FIGURES` (learning-curve, prediction, model-convergence,
benchmark-box, benchmark-curves, pagerank-original, pagerank-change, evolution, online); the inputs are CSV
or Parquet tables (learning-curve takes several). ``swarmkit figure index --out results/index.md results``
writes the summary page of a results folder instead.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from swarmkit.errors import SwarmkitError

NAME = "figure"
HELP = "Draw one of the paper's figures (PNG and PDF) from result tables, or the summary page (index)."

INDEX = "index"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from swarmkit.plots.registry import FIGURES

    names = [*FIGURES, INDEX]
    lines = [f"  {n:<18} Fig. {f.paper_figure}: {f.caption}" for n, f in FIGURES.items()]
    lines.append(f"  {INDEX:<18} summary page (Markdown) of a results folder: INPUT is the folder")
    parser.formatter_class = argparse.RawDescriptionHelpFormatter
    parser.epilog = "figures:\n" + "\n".join(lines)
    parser.add_argument("name", choices=names, metavar="name", help="figure to draw (see below)")
    parser.add_argument(
        "inputs", nargs="+", type=Path, metavar="INPUT", help="input table(s), .csv or .parquet"
    )
    parser.add_argument("--case", help="case-study name for the title (required except for index)")
    parser.add_argument(
        "--out", required=True, type=Path, help="output path without extension (.png and .pdf are written)"
    )
    parser.add_argument("--run-id", type=int, default=None, help="prediction only: the run to draw")


def run(args: argparse.Namespace) -> int:
    from swarmkit.plots.registry import FIGURES
    from swarmkit.plots.summary import write_index

    if args.name == INDEX:
        if len(args.inputs) != 1:
            raise SwarmkitError(f"figure index: expected one results folder, got {len(args.inputs)} inputs")
        print(write_index(args.inputs[0], args.out))
        return 0
    spec = FIGURES[args.name]
    if not args.case:
        raise SwarmkitError(f"figure {args.name}: --case is required (the case study named in the title)")
    if args.run_id is not None and args.name != "prediction":
        raise SwarmkitError(f"figure {args.name}: --run-id applies to the prediction figure only")
    if not spec.multiple_inputs and len(args.inputs) != 1:
        raise SwarmkitError(f"figure {args.name}: expected one input table, got {len(args.inputs)}")
    data = args.inputs if spec.multiple_inputs else args.inputs[0]
    kw = {"run_id": args.run_id} if args.run_id is not None else {}
    for path in spec.function(data, case=args.case, out=args.out, **kw):
        print(path)
    return 0
