"""``swarmkit evolve``: standard or model-based hybrid evolution of a policy (paper Fig. 11 and the evolved
benchmark of Figs. 7-8), with a checkpoint after every generation."""

from __future__ import annotations

import argparse
from pathlib import Path

from swarmkit.commands._common import add_case_arguments, add_threads_argument, resolve_case, set_threads
from swarmkit.errors import SwarmkitError
from swarmkit.settings import add_settings_arguments, settings_from_args


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from swarmkit.steps.evolve import Settings

    add_case_arguments(parser)
    add_settings_arguments(parser, Settings)
    parser.add_argument(
        "--checkpoint", default=None, help="checkpoint file, rewritten after every generation"
    )
    parser.add_argument(
        "--resume", action="store_true", help="continue from --checkpoint (same settings; more generations)"
    )
    parser.add_argument("--out-logbook", required=True, help="logbook CSV (one row per generation)")
    parser.add_argument("--out-policy", required=True, help="policy file of the final generation's best")
    add_threads_argument(parser)
    parser.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")


def run(args: argparse.Namespace) -> int:
    from swarmkit.steps import evolve as step

    case = resolve_case(args)
    set_threads(args.threads)
    if args.robots is not None:  # parsed by the setting's parser (swarmkit.sim.plan.parse_robots)
        lo, hi = args.robots
        if not 1 <= lo <= hi:
            raise SwarmkitError(f"--robots {lo}-{hi}: expected 1 <= LO <= HI")
    step.run(
        settings_from_args(step.Settings, args),
        step.Inputs(case=case, resume=args.resume),
        step.Outputs(
            logbook=Path(args.out_logbook),
            policy=Path(args.out_policy),
            checkpoint=None if args.checkpoint is None else Path(args.checkpoint),
        ),
        progress=not args.no_progress,
    )
    return 0
