"""``swarmkit benchmark``: simulate a policy (or random policies) and store every run's F_g(t)."""

from __future__ import annotations

import argparse

from swarmkit.commands._common import add_case_arguments, add_threads_argument, resolve_case, set_threads
from swarmkit.settings import add_settings_arguments, settings_from_args
from swarmkit.steps.benchmark import Settings


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_case_arguments(parser)
    parser.add_argument("--policy", required=True, help="policy file, or 'random' for random policies")
    add_settings_arguments(parser, Settings)
    add_threads_argument(parser)
    parser.add_argument("--out", required=True, help="output Parquet file")


def run(args: argparse.Namespace) -> int:
    from swarmkit.eta.record import job_progress
    from swarmkit.steps import benchmark as step

    case = resolve_case(args)
    set_threads(args.threads)
    settings = settings_from_args(Settings, args)
    name = f"benchmark {case.name} {settings.series or args.policy} ({settings.engine})"
    with job_progress("benchmark", name, "run", 0) as record:
        step.run(
            settings,
            step.Inputs(case=case, policy=args.policy),
            step.Outputs(table=args.out),
            threads=args.threads,
            on_progress=record.callback(),
        )
    return 0
