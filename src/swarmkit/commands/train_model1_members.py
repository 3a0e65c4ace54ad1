"""``swarmkit train-model1-members``: the extra Model 1 networks of the S_des confidence rule."""

from __future__ import annotations

import argparse
from pathlib import Path

from swarmkit.settings import add_settings_arguments, settings_from_args


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from swarmkit.steps.model1 import MembersSettings

    parser.add_argument("--train", required=True, metavar="DIR", help="training dataset folder")
    parser.add_argument("--validate", metavar="DIR", help="VS1 dataset folder (each member's correlation)")
    parser.add_argument(
        "--out-dir", required=True, metavar="DIR", help="folder for member1.pt .. member<K-1>.pt (+ sidecars)"
    )
    add_settings_arguments(parser, MembersSettings)


def run(args: argparse.Namespace) -> int:
    from swarmkit.eta.record import job_progress
    from swarmkit.steps import model1 as step

    name = f"train-model1-members {args.train}"
    with job_progress("train-model1-members", name, "training run", 0) as record:
        models = step.train_members(
            settings_from_args(step.MembersSettings, args),
            step.MembersInputs(
                train=Path(args.train), validate=None if args.validate is None else Path(args.validate)
            ),
            Path(args.out_dir),
            on_progress=record.callback(),
        )
    for k, m in enumerate(models, start=1):
        vs1 = m.metrics_.get("VS1")
        extra = f", VS1 mean correlation {vs1['mean']:.3f}" if vs1 else ""
        print(f"member {k}: seed {m.seed}{extra}")
    print(f"{len(models)} members trained together in {models[0].fit_seconds_:.1f} s")
    return 0
