"""``swarmkit animate``: simulate one run and write it as a GIF (MP4 with ffmpeg) or a PNG still."""

from __future__ import annotations

import argparse

from swarmkit.commands._common import add_case_arguments
from swarmkit.settings import add_settings_arguments, settings_from_args
from swarmkit.steps.animate import Settings


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_case_arguments(parser, positional=False)
    add_settings_arguments(parser, Settings)
    parser.add_argument("--out", required=True, help="output file: .gif, .mp4 (needs ffmpeg) or .png")


def run(args: argparse.Namespace) -> int:
    from swarmkit.commands._common import resolve_case
    from swarmkit.steps import animate as step

    info = step.run(settings_from_args(Settings, args), resolve_case(args), args.out)
    print(f"wrote {info.path} ({info.n_frames} frames, final F_g = {info.final_fitness:.3f})")
    return 0
