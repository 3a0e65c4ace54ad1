"""``swarmkit animate``: simulate one run and write it as a GIF (MP4 with ffmpeg) or a PNG still."""

from __future__ import annotations

import argparse

from swarmkit.commands._common import add_case_arguments

NAME = "animate"
HELP = "simulate one run and animate it (.gif; .mp4 if ffmpeg is installed; .png for one frame)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_case_arguments(parser, positional=False)
    parser.add_argument(
        "--policy", default="random", help="a policy file, or 'random' (drawn from the run's seed; default)"
    )
    parser.add_argument("--seed", type=int, default=0, help="root seed of the run (default 0)")
    parser.add_argument(
        "--arena", default="square20", help="square20 (default) | square10 | random | wall file"
    )
    parser.add_argument("--robots", type=int, default=20, help="swarm size (default 20)")
    parser.add_argument("--duration", type=float, default=60.0, help="simulated time T [s] (default 60)")
    parser.add_argument("--out", required=True, help="output file: .gif, .mp4 (needs ffmpeg) or .png")
    parser.add_argument(
        "--fps",
        type=float,
        default=10.0,
        help="frames per second; a frame is 0.5 s (default 10 = 5x real time)",
    )
    parser.add_argument("--dpi", type=int, default=90, help="resolution (default 90: 864 x 612 pixels)")
    parser.add_argument(
        "--time", type=float, default=None, help="for a .png: the moment to draw [s] (default: the end)"
    )
    parser.add_argument(
        "--dataset", default="animate", help="dataset name in the run's seed (default animate)"
    )
    parser.add_argument("--run", type=int, default=0, help="run index in the run's seed (default 0)")


def run(args: argparse.Namespace) -> int:
    from swarmkit.animate import animate_run
    from swarmkit.commands._common import resolve_case

    info = animate_run(
        resolve_case(args),
        out=args.out,
        policy=args.policy,
        seed=args.seed,
        arena=args.arena,
        robots=args.robots,
        duration=args.duration,
        dataset=args.dataset,
        run=args.run,
        fps=args.fps,
        dpi=args.dpi,
        still_time=args.time,
    )
    print(f"wrote {info.path} ({info.n_frames} frames, final F_g = {info.final_fitness:.3f})")
    return 0
