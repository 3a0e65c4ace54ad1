"""``swarmkit figure <name> --case B1 --out results/B1/figures/fig4 INPUT...``: draw one paper figure.

``<name>`` is one of :data:`swarmkit.plots.FIGURES` (learning-curve, prediction, model-convergence,
benchmark-box, benchmark-curves, pagerank-original, pagerank-change, evolution, online); the inputs are CSV
or Parquet tables; several are concatenated (one file per series or validation set, say). The summary page
that shows them all is ``swarmkit summary``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from swarmkit.settings import add_settings_arguments, settings_from_args
from swarmkit.steps.figures import Settings


def add_arguments(parser: argparse.ArgumentParser) -> None:
    # The registry is light (no matplotlib): the CLI's start-up stays fast.
    from swarmkit.plots.registry import FIGURES

    lines = [f"  {n:<18} Fig. {f.paper_figure}: {f.caption}" for n, f in FIGURES.items()]
    parser.formatter_class = argparse.RawDescriptionHelpFormatter
    parser.epilog = "figures:\n" + "\n".join(lines)
    parser.add_argument("name", choices=list(FIGURES), metavar="name", help="figure to draw (see below)")
    parser.add_argument(
        "inputs",
        nargs="+",
        type=Path,
        metavar="INPUT",
        help="input table(s), .csv or .parquet (concatenated)",
    )
    parser.add_argument("--case", required=True, help="case-study name, shown in the title (e.g. B1)")
    parser.add_argument(
        "--out", required=True, type=Path, help="output path without extension (.png and .pdf are written)"
    )
    add_settings_arguments(parser, Settings)


def run(args: argparse.Namespace) -> int:
    from swarmkit.steps import figures as step

    inputs = step.Inputs(name=args.name, case=args.case, tables=args.inputs)
    for path in step.run(settings_from_args(Settings, args), inputs, step.Outputs(stem=args.out)):
        print(path)
    return 0
