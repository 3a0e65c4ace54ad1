"""``swarmkit inspect <case> --policy FILE --model2 FILE --desired FILE --out DIR``: a policy as pictures.

Writes, in DIR: ``policy_heatmap.{png,pdf}`` (the policy, states × actions), ``transition_graph.{png,pdf}``
and ``transition_graph.dot`` (the graph of G under the policy), ``counterexamples.{png,pdf}`` (Table 2 on
that graph) and, with ``--baseline-policy``, ``pagerank_change.{png,pdf}`` (baseline → policy, as Fig. 10).
How to read them: docs/inspect.md.
"""

from __future__ import annotations

import argparse

NAME = "inspect"
HELP = "draw a policy and its transition graph (heat map, graph of G with Table 2's counterexamples, DOT)"

#: swarmkit.inspection.THRESHOLD and swarmkit.plots.inspection.LAYOUTS, repeated so that building the parser
#: stays light (no networkx, numba or matplotlib); a test keeps them equal.
THRESHOLD = 0.02
LAYOUTS = ("circular", "shell", "spring", "kamada-kawai")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("case", help="case study (A, B1, B2, C)")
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
    parser.add_argument(
        "--threshold",
        type=float,
        default=THRESHOLD,
        help=f"draw transitions more likely than this ({THRESHOLD:g})",
    )
    parser.add_argument(
        "--layout", choices=LAYOUTS, default="circular", help="node layout (networkx; default circular)"
    )


def run(args: argparse.Namespace) -> int:
    from swarmkit.inspection import inspect_files, write_inspection

    insp = inspect_files(
        args.case,
        policy_path=args.policy,
        model2_path=args.model2,
        desired_path=args.desired,
        verification_path=args.verification,
        baseline_path=args.baseline_policy,
        threshold=args.threshold,
    )
    for path in write_inspection(insp, args.out, layout=args.layout):
        print(path)
    return 0
