"""``swarmkit verify``: check deadlocks and Propositions 1-2 for a policy on Model 2 (Table 2)."""

from __future__ import annotations

import argparse

NAME = "verify"
HELP = "verify a policy on Model 2: static states, Propositions 1 and 2 (Table 2, Markdown and JSON)"


#: Defaults of swarmkit.verify (STATIC_TOL, EDGE_TOL), repeated so that building the parser does not import
#: networkx and numba (every CLI call builds every sub-command's parser); a test keeps them equal.
STATIC_TOL = 1e-3
EDGE_TOL = 1e-8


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
    parser.add_argument(
        "--static-tol",
        type=float,
        default=STATIC_TOL,
        help=f"S_static: raw row sum of H_pi <= this ({STATIC_TOL:g})",
    )
    parser.add_argument(
        "--edge-tol", type=float, default=EDGE_TOL, help=f"graph edge threshold ({EDGE_TOL:g})"
    )


def run(args: argparse.Namespace) -> int:
    from swarmkit.verify import verify_files

    report = verify_files(
        args.model2,
        args.policy,
        args.desired,
        args.out_md,
        args.out_json,
        out_pagerank=args.pagerank_out,
        static_tol=args.static_tol,
        edge_tol=args.edge_tol,
    )
    outcomes = ", ".join(f"{c.name} {c.outcome}" for c in report.conditions)
    print(f"verify: case {report.case}, {outcomes}; deadlock: {report.deadlock}")
    return 0
