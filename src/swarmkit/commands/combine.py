"""``swarmkit combine``: concatenate the shards of a dataset into one dataset folder."""

from __future__ import annotations

import argparse


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", required=True, help="output dataset folder")
    parser.add_argument("shards", nargs="+", metavar="SHARD_DIR", help="the shard folders (any order)")


def run(args: argparse.Namespace) -> int:
    from swarmkit.steps import simulate as step

    step.run_combine(args.shards, step.Outputs(folder=args.out))
    return 0
