"""``swarmkit train-model1``: train Model 1 on a training dataset, recording its validation learning curve."""

from __future__ import annotations

import argparse

NAME = "train-model1"
HELP = "Train Model 1 (the micro-macro network) and record its learning curve on validation sets (Fig. 4)."


def add_arguments(parser: argparse.ArgumentParser) -> None:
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
    parser.add_argument("--case", help="refuse training data that is not of this case")
    parser.add_argument("--cross-case", action="store_true", help="allow validation sets of another case")
    parser.add_argument("--epochs", type=int, help="passes over each training run (default 10)")
    parser.add_argument("--batch-size", type=int, help="samples per Adam step (default 32)")
    parser.add_argument("--hidden", type=int, help="hidden layer width (default: the case's, Table 1)")
    parser.add_argument("--layers", type=int, help="hidden H x H layers (default 3)")
    parser.add_argument("--lr", type=float, help="Adam learning rate (default: the case's, Table 1)")
    parser.add_argument("--target-scaling", choices=("standardize", "none"), help="default standardize")
    parser.add_argument(
        "--tied-hidden", action="store_true", default=None, help="share hidden weights (original)"
    )
    parser.add_argument("--seed", type=int, help="seed of initialisation and shuffling (default 0)")
    parser.add_argument("--threads", type=int, help="torch CPU threads (default 1; more is slower here)")
    parser.add_argument("--record-every", type=int, default=10, help="curve resolution in training runs")


def run(args: argparse.Namespace) -> int:
    from swarmkit.model1 import train_model1  # lazy: the CLI imports every command module

    model = train_model1(
        args.train,
        args.validate,
        args.out,
        names=args.names,
        case=args.case,
        cross_case=args.cross_case,
        record_every=args.record_every,
        curve_out=args.curve_out,
        epochs=args.epochs,
        batch_size=args.batch_size,
        hidden=args.hidden,
        layers=args.layers,
        lr=args.lr,
        target_scaling=args.target_scaling,
        tied_hidden=args.tied_hidden,
        seed=args.seed,
        threads=args.threads,
    )
    for name, m in model.metrics_.items():
        print(
            f"{name}: mean correlation {m['mean']:.3f} over {m['n_runs']} runs "
            f"({m['n_constant_excluded']} constant-F_g runs left out)"
        )
    return 0
