"""``swarmkit inspect <case> --policy FILE --model2 FILE --desired FILE --out DIR``: a policy as pictures.

Writes, in DIR: ``policy_heatmap.{png,pdf}`` (the policy, states × actions), ``transition_graph.{png,pdf}``
and ``transition_graph.dot`` (the graph of G under the policy), ``counterexamples.{png,pdf}`` (Table 2 on
that graph) and, with ``--baseline-policy``, ``pagerank_change.{png,pdf}`` (baseline → policy, as Fig. 10).
How to read them: docs/inspect.md.
"""

from __future__ import annotations

import argparse

from swarmkit.settings import add_settings_arguments, settings_from_args
from swarmkit.steps.inspect import Settings


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("case", help="case study (A, B1, B2, C, or one added with swarmkit --case-module)")
    parser.add_argument("--policy", required=True, help="policy file (YAML) to inspect")
    parser.add_argument("--model2", required=True, help="Model 2 file written by 'swarmkit model2'")
    parser.add_argument(
        "--desired", required=True, help="desired-state file (JSON with 'case' and 'desired')"
    )
    parser.add_argument(
        "--verification",
        default=None,
        help="verification JSON of this policy ('swarmkit verify --out-json'); default: verify here",
    )
    parser.add_argument(
        "--baseline-policy",
        default=None,
        help="a second policy (e.g. a random one): also draw the PageRank change baseline -> policy",
    )
    parser.add_argument("--out", required=True, help="output folder")
    add_settings_arguments(parser, Settings)


def run(args: argparse.Namespace) -> int:
    from swarmkit.steps import inspect as step

    inputs = step.Inputs(
        case=args.case,
        policy=args.policy,
        model2=args.model2,
        desired=args.desired,
        verification=args.verification,
        baseline=args.baseline_policy,
    )
    for path in step.run(settings_from_args(Settings, args), inputs, step.Outputs(folder=args.out)):
        print(path)
    return 0
