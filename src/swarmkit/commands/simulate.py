"""``swarmkit simulate``: simulate a dataset (or one shard of it) into runs/log/transitions.parquet."""

from __future__ import annotations

import argparse

from swarmkit.commands._common import add_case_arguments, add_threads_argument, resolve_case
from swarmkit.settings import add_settings_arguments, settings_from_args
from swarmkit.steps.simulate import Settings


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_case_arguments(parser)
    add_settings_arguments(parser, Settings)
    parser.add_argument("--out", required=True, help="output folder")
    add_threads_argument(parser)


def run(args: argparse.Namespace) -> int:
    from swarmkit.steps import simulate as step

    step.run(
        settings_from_args(Settings, args),
        step.Inputs(case=resolve_case(args)),
        step.Outputs(folder=args.out),
        threads=args.threads,
    )
    return 0
