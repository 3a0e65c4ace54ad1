"""``swarmkit train-model1``: train Model 1 on a training dataset, recording its validation learning curve."""

from __future__ import annotations

import argparse
from pathlib import Path

from swarmkit.settings import add_settings_arguments, settings_from_args


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from swarmkit.steps.model1 import Settings

    parser.add_argument("--train", required=True, metavar="DIR", help="training dataset folder")
    parser.add_argument(
        "--validate", nargs="+", default=[], metavar="DIR", help="validation dataset folders (VS1 VS2 VS3)"
    )
    parser.add_argument(
        "--names", nargs="+", metavar="NAME", help="names of the validation sets in the curve"
    )
    parser.add_argument(
        "--out", required=True, metavar="FILE", help="weights file (model1.pt); sidecar beside"
    )
    parser.add_argument(
        "--curve-out", metavar="CSV", help="learning curve (default: learning_curve.csv beside --out)"
    )
    add_settings_arguments(parser, Settings)


def run(args: argparse.Namespace) -> int:
    from swarmkit.eta.record import job_progress
    from swarmkit.steps import model1 as step

    with job_progress("train-model1", f"train-model1 {args.train}", "training run", 0) as record:
        model = step.run(
            settings_from_args(step.Settings, args),
            step.Inputs(
                train=Path(args.train),
                validate=tuple(Path(p) for p in args.validate),
                names=None if args.names is None else tuple(args.names),
            ),
            step.Outputs(
                model=Path(args.out), curve=None if args.curve_out is None else Path(args.curve_out)
            ),
            on_progress=record.callback(),
        )
    for name, m in model.metrics_.items():
        mean = "none" if m["mean"] is None else f"{m['mean']:.3f}"  # None: every run's F_g was constant
        print(
            f"{name}: mean correlation {mean} over {m['n_runs']} runs "
            f"({m['n_constant_excluded']} constant-F_g runs left out)"
        )
    return 0
