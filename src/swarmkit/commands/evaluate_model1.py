"""``swarmkit evaluate-model1``: a saved Model 1 on a dataset (Fig. 4's cross-case lines, Fig. 5)."""

from __future__ import annotations

import argparse

NAME = "evaluate-model1"
HELP = "Evaluate a saved Model 1 on a dataset: per-run correlations or the learning curve, and one run's F_g."


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--model", required=True, metavar="FILE", help="weights file (model1.pt)")
    parser.add_argument("--data", required=True, metavar="DIR", help="dataset folder to evaluate on")
    parser.add_argument("--out", metavar="CSV", help="per-run correlations, or the curve with --curve")
    parser.add_argument("--cross-case", action="store_true", help="allow a dataset of another case")
    parser.add_argument("--curve", action="store_true", help="learning curve over the training snapshots")
    parser.add_argument("--name", help="name of the set in the output (default: the dataset's)")
    parser.add_argument(
        "--prediction-out", "--sample-out", metavar="CSV", help="one run's true and predicted F_g (Fig. 5)"
    )
    parser.add_argument(
        "--prediction-run", "--sample-run", type=int, metavar="RUN_ID", help="that run (default: median r)"
    )


def run(args: argparse.Namespace) -> int:
    from swarmkit.model1 import evaluate_model1  # lazy: the CLI imports every command module

    table = evaluate_model1(
        args.model,
        args.data,
        args.out,
        cross_case=args.cross_case,
        curve=args.curve,
        name=args.name,
        prediction_out=args.prediction_out,
        prediction_run=args.prediction_run,
    )
    if args.curve:
        last = table.iloc[-1]
        print(f"{last['set']}: mean correlation {last['mean']:.3f} after {last['runs_seen']} training runs")
    else:
        used = table[~table.constant]
        print(
            f"mean correlation {used.pearson.mean():.3f} over {len(used)} runs "
            f"({int(table.constant.sum())} constant-F_g runs left out)"
        )
    return 0
