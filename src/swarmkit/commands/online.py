"""``swarmkit online A --variant shared --desired results/A/desired.json --out T.parquet --npz M.npz``.

The robots start from a blank Model 2 and learn it while they run, re-optimising their policy for S_des once
per decision period (paper section "Framework implementation with online learning", Fig. 12).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from swarmkit.commands._common import add_case_arguments, resolve_case
from swarmkit.settings import add_settings_arguments, settings_from_args


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from swarmkit.steps.online import Settings

    add_case_arguments(parser)
    add_settings_arguments(parser, Settings)
    parser.add_argument("--desired", required=True, help="desired-state file of the case (desired.json)")
    parser.add_argument("--out", required=True, help="output Parquet table: F_g(t) of every run")
    parser.add_argument("--npz", required=True, help="output NPZ file: final policies and models")


def run(args: argparse.Namespace) -> int:
    from swarmkit.steps import online

    case = resolve_case(args)
    settings = settings_from_args(online.Settings, args)
    online.run(settings, case, args.desired, online.Outputs(table=Path(args.out), npz=Path(args.npz)))
    return 0
