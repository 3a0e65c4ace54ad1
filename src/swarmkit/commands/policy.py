"""``swarmkit policy show FILE``: print a policy file as a labelled table."""

from __future__ import annotations

import argparse

from swarmkit.settings import add_settings_arguments, settings_from_args
from swarmkit.steps.policy import Settings


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="policy_command", metavar="<action>", required=True)
    show = sub.add_parser("show", help="print a policy as a table: states as rows, actions as columns")
    show.add_argument("file", help="policy file (YAML, docs/formats.md)")
    show.add_argument("--case", default=None, help="fail unless the policy is for this case")
    add_settings_arguments(show, Settings)


def run(args: argparse.Namespace) -> int:
    from swarmkit.policy import format_policy, read_policy

    decimals = settings_from_args(Settings, args).decimals
    print(format_policy(read_policy(args.file, case=args.case), decimals=decimals))
    return 0
