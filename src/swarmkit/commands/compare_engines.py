"""``swarmkit compare-engines``: final F_g of reference policies under the numba and pymunk engines."""

from __future__ import annotations

import argparse

from swarmkit.commands._common import add_case_arguments, add_threads_argument, resolve_case

NAME = "compare-engines"
HELP = "final fitness of reference policies under both engines, with Welch's t and Mann-Whitney (CSV)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_case_arguments(parser)
    parser.add_argument("--runs", type=int, default=100, help="runs per policy and engine (default 100)")
    parser.add_argument("--robots", type=int, default=None, help="swarm size (default: the case's)")
    parser.add_argument("--duration", type=float, default=None, help="simulated time T [s] (default: case's)")
    parser.add_argument("--seed", type=int, default=0, help="root seed")
    add_threads_argument(parser)
    parser.add_argument("--out", required=True, help="output CSV file")


def run(args: argparse.Namespace) -> int:
    from swarmkit.commands._common import set_threads
    from swarmkit.errors import SwarmkitError
    from swarmkit.sim2sim import engine_comparison, write_sim2sim

    case = resolve_case(args)
    if args.runs < 2:
        raise SwarmkitError(f"--runs {args.runs}: expected at least 2 runs per policy for the tests")
    set_threads(args.threads)
    table = engine_comparison(
        case,
        runs=args.runs,
        n_robots=args.robots if args.robots is not None else case.benchmark_robots,
        duration=args.duration if args.duration is not None else case.duration,
        root_seed=args.seed,
        processes=args.threads,
    )
    write_sim2sim(args.out, table)
    return 0
