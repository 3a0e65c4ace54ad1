"""``swarmkit optimize``: PageRank-based policy optimisation on Model 2 (no simulation)."""

from __future__ import annotations

import argparse

from swarmkit.settings import add_settings_arguments, settings_from_args
from swarmkit.steps.optimize import Settings


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--model2", required=True, help="Model 2 file written by 'swarmkit model2'")
    parser.add_argument(
        "--desired", required=True, help="desired-state file (JSON with 'case' and 'desired')"
    )
    # The seed stays a required option, as before: a policy file records it.
    parser.add_argument(
        "--seed", type=int, required=True, help="root seed (the GA's: step_seed(root, case, 'optimize'))"
    )
    add_settings_arguments(parser, Settings, skip=("seed",))
    parser.add_argument(
        "--evidence", default=None, help="action-evidence file from 'swarmkit model2 --evidence-out'"
    )
    parser.add_argument("--log", default=None, help="optional JSON file: F_pr before/after and the logbook")
    parser.add_argument("--out", required=True, help="output policy file (YAML)")


def run(args: argparse.Namespace) -> int:
    from swarmkit.steps import optimize as step

    result = step.run(
        settings_from_args(Settings, args),
        step.Inputs(model2=args.model2, desired=args.desired, evidence=args.evidence),
        step.Outputs(policy=args.out, log=args.log),
    )
    pinned = f"; blind spots pinned: {result.blind_spots}" if result.blind_spots else ""
    print(
        f"optimize ({result.method}): case {result.case}, F_pr {result.initial_fitness:.6g} (training policy)"
        f" -> {result.fitness:.6g}{pinned}"
    )
    return 0
