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
    from swarmkit.eta.record import job_progress
    from swarmkit.steps import simulate as step

    case = resolve_case(args)  # before the progress record: a data-only case writes nothing
    settings = settings_from_args(Settings, args)
    shard = f" shard {settings.shard}" if settings.shard else ""
    with job_progress("simulate", f"simulate {args.case} {settings.dataset}{shard}", "run", 0) as record:
        step.run(
            settings,
            step.Inputs(case=case),
            step.Outputs(folder=args.out),
            threads=args.threads,
            on_progress=record.callback(),
        )
    return 0
