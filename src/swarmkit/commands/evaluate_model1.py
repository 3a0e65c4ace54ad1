"""``swarmkit evaluate-model1``: a saved Model 1 on a dataset (Fig. 4's cross-case lines, Fig. 5)."""

from __future__ import annotations

import argparse
from pathlib import Path

from swarmkit.settings import add_settings_arguments, settings_from_args


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from swarmkit.steps.model1 import EvaluateSettings

    parser.add_argument("--model", required=True, metavar="FILE", help="weights file (model1.pt)")
    parser.add_argument("--data", required=True, metavar="DIR", help="dataset folder to evaluate on")
    parser.add_argument("--out", metavar="CSV", help="per-run correlations, or the curve with --curve")
    parser.add_argument(
        "--prediction-out", "--sample-out", metavar="CSV", help="one run's true and predicted F_g (Fig. 5)"
    )
    add_settings_arguments(parser, EvaluateSettings, skip=("prediction_run",))
    parser.add_argument(  # kept by hand for its old alias --sample-run
        "--prediction-run",
        "--sample-run",
        dest="prediction_run",
        type=int,
        metavar="RUN_ID",
        help="the run shown in --prediction-out (default: the run of median correlation)",
    )


def run(args: argparse.Namespace) -> int:
    from swarmkit.steps import model1 as step

    table = step.evaluate(
        settings_from_args(step.EvaluateSettings, args),
        step.EvaluateInputs(model=Path(args.model), data=Path(args.data)),
        step.EvaluateOutputs(
            scores=None if args.out is None else Path(args.out),
            prediction=None if args.prediction_out is None else Path(args.prediction_out),
        ),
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
