"""``swarmkit desired-states``: S_des, the set of local states that Model 1 rates best."""

from __future__ import annotations

import argparse

NAME = "desired-states"
HELP = "Extract the desired local states S_des by maximising Model 1 over sets of observed states."


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--model", required=True, metavar="FILE", help="weights file (model1.pt)")
    parser.add_argument("--train", required=True, metavar="DIR", help="training dataset (observed states)")
    parser.add_argument("--out", required=True, metavar="JSON", help="output file (desired.json)")
    parser.add_argument("--method", choices=("auto", "exhaustive", "ga"), default="auto")
    parser.add_argument(
        "--query",
        choices=("fractions", "binary", "mixture"),
        default="fractions",
        help="how a set B is put to Model 1: B/sum(B), raw 0/1 (the original), or mixed into the mean P_s",
    )
    parser.add_argument("--seed", type=int, default=0, help="GA seed")
    parser.add_argument("--top", type=int, default=10, help="how many best sets to report")


def run(args: argparse.Namespace) -> int:
    from swarmkit.desired import desired_states_step  # lazy: the CLI imports every command module

    result = desired_states_step(
        args.model, args.train, args.out, method=args.method, seed=args.seed, top=args.top, query=args.query
    )
    print(f"S_des = {list(result.desired)} (predicted F_g {result.predicted_fitness:.3f}, {result.method})")
    return 0
