"""``swarmkit verify``: check deadlocks and Propositions 1-2 for a policy on Model 2 (Table 2)."""

from __future__ import annotations

import argparse

from swarmkit.settings import add_settings_arguments, settings_from_args
from swarmkit.steps.verify import Settings


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--model2", required=True, help="Model 2 file written by 'swarmkit model2'")
    parser.add_argument("--policy", required=True, help="policy file (YAML)")
    parser.add_argument(
        "--desired", required=True, help="desired-state file (JSON with 'case' and 'desired')"
    )
    parser.add_argument("--out-md", required=True, help="report in Table 2's layout (Markdown)")
    parser.add_argument("--out-json", required=True, help="report as JSON")
    parser.add_argument(
        "--pagerank-out",
        "--out-pagerank",
        dest="pagerank_out",
        default=None,
        help="optional PageRank analysis table of Figs. 9-10 (CSV; JSON or Parquet by extension)",
    )
    add_settings_arguments(parser, Settings)


def run(args: argparse.Namespace) -> int:
    from swarmkit.steps import verify as step

    report = step.run(
        settings_from_args(Settings, args),
        step.Inputs(model2=args.model2, policy=args.policy, desired=args.desired),
        step.Outputs(md=args.out_md, json=args.out_json, pagerank=args.pagerank_out),
    )
    outcomes = ", ".join(f"{c.name} {c.outcome}" for c in report.conditions)
    print(f"verify: case {report.case}, {outcomes}; deadlock: {report.deadlock}")
    return 0
