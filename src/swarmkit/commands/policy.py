"""``swarmkit policy show FILE``: print a policy file as a labelled table."""

from __future__ import annotations

import argparse

NAME = "policy"
HELP = "inspect policy files (show: a labelled table of the probabilities)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="policy_command", metavar="<action>", required=True)
    show = sub.add_parser("show", help="print a policy as a table: states as rows, actions as columns")
    show.add_argument("file", help="policy file (YAML, docs/formats.md)")
    show.add_argument("--case", default=None, help="fail unless the policy is for this case")
    show.add_argument("--decimals", type=int, default=3, help="decimals shown (default 3)")


def run(args: argparse.Namespace) -> int:
    from swarmkit.policy import format_policy, read_policy

    policy = read_policy(args.file, case=args.case)
    print(format_policy(policy, decimals=args.decimals))
    return 0
