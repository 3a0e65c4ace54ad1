"""``swarmkit model2``: sum a dataset's transition counts into Model 2 (the transition model)."""

from __future__ import annotations

import argparse

from swarmkit.settings import add_settings_arguments, settings_from_args
from swarmkit.steps.model2 import Settings


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--dataset", required=True, help="dataset folder (runs, log, transitions)")
    parser.add_argument("--out", required=True, help="model file (JSON; the counts go beside it as .npz)")
    parser.add_argument(
        "--convergence-out",
        default=None,
        help="optional Fig. 6 table (Parquet, or CSV by extension): estimate after i runs minus final",
    )
    parser.add_argument(
        "--evidence-out",
        default=None,
        help="optional action-evidence file (JSON): per-state effect of the action, for blind spots",
    )
    add_settings_arguments(parser, Settings)


def run(args: argparse.Namespace) -> int:
    from swarmkit.steps import model2 as step

    model = step.run(
        settings_from_args(Settings, args),
        step.Inputs(dataset=args.dataset),
        step.Outputs(model=args.out, convergence=args.convergence_out, evidence=args.evidence_out),
    )
    info = model.unobserved
    print(
        f"model2: case {model.case}, {model.n_runs_} runs, {int(model.counts_actions_.sum())} action and "
        f"{int(model.counts_env_.sum())} environment transitions; "
        + (f"no information on state(s) {', '.join(map(str, info))}" if info else "every state observed")
    )
    return 0
