"""``swarmkit optimize``: PageRank-based policy optimisation on Model 2 (no simulation)."""

from __future__ import annotations

import argparse

NAME = "optimize"
HELP = "optimise a policy for the desired states by the PageRank fitness F_pr on Model 2"


#: Defaults of swarmkit.optimize (POPULATION, GENERATIONS), repeated so that building the parser does not
#: import numba and DEAP (every CLI call builds every sub-command's parser); a test keeps them equal.
POPULATION = 20
GENERATIONS = 500


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--model2", required=True, help="Model 2 file written by 'swarmkit model2'")
    parser.add_argument(
        "--desired", required=True, help="desired-state file (JSON with 'case' and 'desired')"
    )
    parser.add_argument("--seed", type=int, required=True, help="seed of the genetic algorithm")
    parser.add_argument(
        "--epsilon", type=float, default=0.0, help="lower bound on every policy entry (default 0: none)"
    )
    parser.add_argument(
        "--population", type=int, default=POPULATION, help=f"GA population (default {POPULATION})"
    )
    parser.add_argument(
        "--generations", type=int, default=GENERATIONS, help=f"GA generations (default {GENERATIONS})"
    )
    parser.add_argument(
        "--method",
        choices=("ga", "exact"),
        default="ga",
        help="ga: the paper's genetic algorithm (default); exact: policy iteration on F_pr's MDP",
    )
    parser.add_argument(
        "--evidence", default=None, help="action-evidence file from 'swarmkit model2 --evidence-out'"
    )
    parser.add_argument(
        "--blind-spot-delta",
        type=float,
        default=None,
        help="pin states whose action evidence (bootstrap upper bound of D_s) is below this (default: none)",
    )
    parser.add_argument("--log", default=None, help="optional JSON file: F_pr before/after and the logbook")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument("--out", required=True, help="output policy file (YAML)")


def run(args: argparse.Namespace) -> int:
    from swarmkit.optimize import optimize_files

    result = optimize_files(
        args.model2,
        args.desired,
        args.out,
        seed=args.seed,
        epsilon=args.epsilon,
        population=args.population,
        generations=args.generations,
        method=args.method,
        evidence_path=args.evidence,
        blind_spot_delta=args.blind_spot_delta,
        log_path=args.log,
        progress=not args.no_progress,
    )
    pinned = f"; blind spots pinned: {result.blind_spots}" if result.blind_spots else ""
    print(
        f"optimize ({result.method}): case {result.case}, F_pr {result.initial_fitness:.6g} (training policy)"
        f" -> {result.fitness:.6g}{pinned}"
    )
    return 0
