"""``swarmkit desired-states``: S_des, the set of local states that Model 1 rates best."""

from __future__ import annotations

import argparse

from swarmkit.settings import add_settings_arguments, settings_from_args
from swarmkit.steps.desired import Settings


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--model", required=True, metavar="FILE", help="weights file (model1.pt)")
    parser.add_argument("--train", required=True, metavar="DIR", help="training dataset (observed states)")
    parser.add_argument("--out", required=True, metavar="JSON", help="output file (desired.json)")
    parser.add_argument(
        "--members",
        nargs="+",
        default=[],
        metavar="FILE",
        help="more Model 1 networks of other seeds (train-model1-members): a state may enter S_des only when "
        "its effect is positive with --confidence over --model and these (mixture query; "
        "docs/optimisation.md section 4)",
    )
    add_settings_arguments(parser, Settings)


def run(args: argparse.Namespace) -> int:
    from swarmkit.steps import desired as step  # lazy: the CLI imports every command module

    result = step.run(
        settings_from_args(Settings, args),
        step.Inputs(model=args.model, train=args.train, members=tuple(args.members)),
        step.Outputs(desired=args.out),
    )
    print(f"S_des = {list(result.desired)} (predicted F_g {result.predicted_fitness:.3f}, {result.method})")
    if result.confidence:
        print(
            f"confident over {len(result.confidence['members'])} networks at "
            f"{result.confidence['level']}: {result.confidence['confident']}"
        )
    return 0
