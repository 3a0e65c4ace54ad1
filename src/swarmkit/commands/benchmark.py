"""``swarmkit benchmark``: simulate a policy (or random policies) and store every run's F_g(t)."""

from __future__ import annotations

import argparse

from swarmkit.commands._common import add_case_arguments, add_threads_argument, resolve_case, set_threads

NAME = "benchmark"
HELP = "benchmark a policy file (or random policies) by simulation: F_g(t) of every run (Figs. 7-8)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_case_arguments(parser)
    parser.add_argument("--policy", required=True, help="policy file, or 'random' for random policies")
    parser.add_argument("--series", default=None, help="series name in the table (default: from --policy)")
    parser.add_argument("--runs", type=int, default=100, help="runs per policy (default 100)")
    parser.add_argument(
        "--random-policies", type=int, default=100, help="number of random policies with --policy random"
    )
    parser.add_argument("--robots", type=int, default=None, help="swarm size (default: the case's)")
    parser.add_argument("--duration", type=float, default=None, help="simulated time T [s] (default: case's)")
    parser.add_argument("--arena", default="square20", help="square20 | square10 | random | wall file")
    parser.add_argument("--seed", type=int, default=0, help="root seed")
    parser.add_argument(
        "--engine", default="numba", choices=("numba", "pymunk"), help="simulation engine (default numba)"
    )
    add_threads_argument(parser)
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument("--out", required=True, help="output Parquet file")


def run(args: argparse.Namespace) -> int:
    from swarmkit.benchmark import benchmark_policies, random_policies, write_benchmark

    case = resolve_case(args)
    set_threads(args.threads)
    if args.policy == "random":
        policies = random_policies(case, args.random_policies, args.seed)
        series = args.series or "Random"
    else:
        from swarmkit.policy import read_policy

        policies = [read_policy(args.policy, case=case.name).matrix]
        series = args.series or "Policy"
    robots = args.robots if args.robots is not None else case.benchmark_robots
    duration = args.duration if args.duration is not None else case.duration
    table = benchmark_policies(
        case,
        policies,
        runs_per_policy=args.runs,
        n_robots=robots,
        duration=duration,
        root_seed=args.seed,
        series=series,
        arena=args.arena,
        progress=not args.no_progress,
        engine=args.engine,
        processes=args.threads,
    )
    config = {
        "case": case.name,
        "policy": args.policy,
        "series": series,
        "runs_per_policy": args.runs,
        "n_policies": len(policies),
        "robots": robots,
        "duration": duration,
        "arena": args.arena,
        "seed": args.seed,
        "params": dict(case.params),
    }
    if args.engine != "numba":
        config["engine"] = args.engine
    write_benchmark(args.out, table, config=config)
    return 0
