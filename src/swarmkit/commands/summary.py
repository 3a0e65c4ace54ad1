"""``swarmkit summary``: the Markdown page that shows every figure and Table 2, per case study."""

from __future__ import annotations

import argparse


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--results", default="results", help="results folder (default: results)")
    parser.add_argument("--out", default=None, help="output Markdown file (default: RESULTS/index.md)")


def run(args: argparse.Namespace) -> int:
    from swarmkit.steps.figures import run_summary

    run_summary(args.results, args.out)
    return 0
