"""``swarmkit simulate``: simulate a dataset (or one shard of it) into runs/log/transitions.parquet."""

from __future__ import annotations

import argparse

from swarmkit.commands._common import add_case_arguments, add_threads_argument, resolve_case

NAME = "simulate"
HELP = "simulate a dataset of runs (random or fixed policy) into a folder of Parquet tables"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_case_arguments(parser)
    parser.add_argument(
        "--dataset", default="train", help="dataset name, part of every run's seed (default train)"
    )
    parser.add_argument("--runs", type=int, default=500, help="runs in the whole dataset (default 500)")
    parser.add_argument(
        "--robots", default=None, help="swarm size N, or a range LO-HI drawn uniformly (default 1-<case max>)"
    )
    parser.add_argument("--duration", type=float, default=None, help="simulated time T [s] (default: case's)")
    parser.add_argument("--arena", default="square20", help="square20 | square10 | random | wall file")
    parser.add_argument("--policy", default="random", help="'random' (one per run, default) or a policy file")
    parser.add_argument("--seed", type=int, default=0, help="root seed (default 0)")
    parser.add_argument("--shard", default=None, metavar="I/K", help="write only shard I (0-based) of K")
    parser.add_argument("--out", required=True, help="output folder")
    parser.add_argument(
        "--engine",
        default="numba",
        choices=("numba", "pymunk"),
        help="numba (point robots, the original's physics; default) or pymunk (rigid discs)",
    )
    add_threads_argument(parser)
    parser.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")


def run(args: argparse.Namespace) -> int:
    from swarmkit.dataset import parse_robots, parse_shard, simulate_dataset

    simulate_dataset(
        resolve_case(args),
        dataset=args.dataset,
        n_runs=args.runs,
        robots=parse_robots(args.robots) if args.robots is not None else None,
        arena=args.arena,
        duration=args.duration,
        policy=args.policy,
        root_seed=args.seed,
        shard=parse_shard(args.shard) if args.shard is not None else None,
        out=args.out,
        threads=args.threads,
        progress=not args.no_progress,
        engine=args.engine,
    )
    return 0
