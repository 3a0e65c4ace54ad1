"""``swarmkit evolve``: standard or model-based hybrid evolution of a policy (paper Fig. 11 and the evolved
benchmark of Figs. 7-8), with a checkpoint after every generation."""

from __future__ import annotations

import argparse

from swarmkit.commands._common import add_case_arguments, add_threads_argument, resolve_case, set_threads

NAME = "evolve"
HELP = "evolve a policy by simulation: standard GA or the model-based hybrid (Fig. 11), checkpointed"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_case_arguments(parser)
    parser.add_argument(
        "--variant", choices=("standard", "model-based"), default="standard", help="evolution variant"
    )
    parser.add_argument("--generations", type=int, default=100, help="generations to run (default 100)")
    parser.add_argument("--population", type=int, default=100, help="population size (default 100)")
    parser.add_argument(
        "--reruns", type=int, default=5, help="simulations per individual and generation (default 5)"
    )
    parser.add_argument(
        "--robots", default="10-19", help="swarm sizes LO-HI drawn uniformly per simulation (default 10-19)"
    )
    parser.add_argument("--duration", type=float, default=None, help="simulated time T [s] (default: case's)")
    parser.add_argument("--arena", default="square20", help="square20 | square10 | random | wall file")
    parser.add_argument("--seed", type=int, default=0, help="root seed (default 0)")
    parser.add_argument("--rep", type=int, default=0, help="repetition index K (default 0)")
    parser.add_argument(
        "--checkpoint", default=None, help="checkpoint file, rewritten after every generation"
    )
    parser.add_argument(
        "--resume", action="store_true", help="continue from --checkpoint (same settings; more generations)"
    )
    hybrid = parser.add_argument_group("model-based hybrid")
    hybrid.add_argument("--pr-population", type=int, default=20, help="PageRank GA population (default 20)")
    hybrid.add_argument(
        "--pr-generations", type=int, default=500, help="PageRank GA generations (default 500)"
    )
    hybrid.add_argument(
        "--desired-method", choices=("auto", "exhaustive", "ga"), default="auto", help="S_des search"
    )
    hybrid.add_argument("--model1-lr", type=float, default=1e-3, help="Model 1 Adam learning rate")
    hybrid.add_argument("--model1-batch-size", type=int, default=256, help="Model 1 mini-batch size")
    hybrid.add_argument("--model1-epochs", type=int, default=1, help="Model 1 passes over each new batch")
    hybrid.add_argument(
        "--model1-max-samples", type=int, default=200_000, help="Model 1 samples per pass, at most"
    )
    parser.add_argument("--out-logbook", required=True, help="logbook CSV (one row per generation)")
    parser.add_argument("--out-policy", required=True, help="policy file of the final generation's best")
    add_threads_argument(parser)
    parser.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")


def run(args: argparse.Namespace) -> int:
    from swarmkit.evolve import EvolutionSettings, evolve_files, parse_robots

    case = resolve_case(args)
    set_threads(args.threads)
    settings = EvolutionSettings(
        variant=args.variant,
        generations=args.generations,
        population=args.population,
        reruns=args.reruns,
        robots=parse_robots(args.robots),
        duration=args.duration,
        arena=args.arena,
        root_seed=args.seed,
        rep=args.rep,
        pr_population=args.pr_population,
        pr_generations=args.pr_generations,
        desired_method=args.desired_method,
        model1_lr=args.model1_lr,
        model1_batch_size=args.model1_batch_size,
        model1_epochs=args.model1_epochs,
        model1_max_samples=args.model1_max_samples,
    )
    evolve_files(
        case,
        settings,
        out_logbook=args.out_logbook,
        out_policy=args.out_policy,
        checkpoint=args.checkpoint,
        resume=args.resume,
        progress=not args.no_progress,
    )
    return 0
