"""``swarmkit compare-engines``: final F_g of reference policies under the numba and pymunk engines."""

from __future__ import annotations

import argparse

from swarmkit.commands._common import add_case_arguments, add_threads_argument, resolve_case
from swarmkit.settings import add_settings_arguments, settings_from_args
from swarmkit.steps.sim2sim import Settings


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_case_arguments(parser)
    add_settings_arguments(parser, Settings)
    add_threads_argument(parser)
    parser.add_argument("--out", required=True, help="output CSV file")


def run(args: argparse.Namespace) -> int:
    from swarmkit.commands._common import set_threads
    from swarmkit.steps import sim2sim as step

    case = resolve_case(args)
    settings = settings_from_args(Settings, args)
    set_threads(args.threads)
    step.run_compare_engines(settings, case, args.out, threads=args.threads)
    return 0
