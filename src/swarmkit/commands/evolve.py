"""``swarmkit evolve``: standard or model-based hybrid evolution of a policy (paper Fig. 11 and the evolved
benchmark of Figs. 7-8), with a checkpoint after every generation."""

from __future__ import annotations

import argparse
from pathlib import Path

from swarmkit.commands._common import add_case_arguments, add_threads_argument, resolve_case, set_threads
from swarmkit.errors import SwarmkitError
from swarmkit.settings import add_settings_arguments, settings_from_args


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from swarmkit.steps.evolve import Settings

    add_case_arguments(parser)
    add_settings_arguments(parser, Settings)
    parser.add_argument(
        "--checkpoint", default=None, help="checkpoint file, rewritten after every generation"
    )
    parser.add_argument(
        "--resume", action="store_true", help="continue from --checkpoint (same settings; more generations)"
    )
    parser.add_argument("--out-logbook", required=True, help="logbook CSV (one row per generation)")
    parser.add_argument("--out-policy", required=True, help="policy file of the final generation's best")
    add_threads_argument(parser)
    parser.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")


def _reporter(case_name: str, settings, generations: int, log_lines: bool):
    """The job's progress record (swarmkit.eta.record) and, without a progress bar, one line on stderr
    (the job's log) per generation at most every 10 s: its generation and its expected end."""
    import sys
    import time

    from swarmkit.eta.record import format_clock, format_duration, job_progress

    name = f"evolve {case_name} {settings.variant} rep {settings.rep}"
    record = job_progress("evolve", name, "generation", generations)
    first = [True]
    last_line = [float("-inf")]

    def on_progress(done: int, total: int) -> None:
        if first[0]:  # the initial population evaluated (or the checkpoint read): rates count from here
            first[0] = False
            record.rebase(done, total)
            if log_lines:
                what = "resumed at" if done else "initial population evaluated,"
                print(f"{name}: {what} generation {done}/{total}", file=sys.stderr, flush=True)
            return
        record.update(done, total)
        now = time.time()
        if log_lines and (now - last_line[0] >= 10.0 or done >= total):
            last_line[0] = now
            rate = record.seconds_per_unit
            end = record.expected_end
            line = f"{name}: generation {done}/{total}"
            if rate is not None and end is not None:
                line += (
                    f", {rate:.2f} s per generation, expected end {format_clock(end)} "
                    f"(in {format_duration(end - now)})"
                )
            print(line, file=sys.stderr, flush=True)

    return record, on_progress


def run(args: argparse.Namespace) -> int:
    from swarmkit.steps import evolve as step

    case = resolve_case(args)
    set_threads(args.threads)
    if args.robots is not None:  # parsed by the setting's parser (swarmkit.sim.plan.parse_robots)
        lo, hi = args.robots
        if not 1 <= lo <= hi:
            raise SwarmkitError(f"--robots {lo}-{hi}: expected 1 <= LO <= HI")
    settings = settings_from_args(step.Settings, args)
    generations = settings.generations if settings.generations is not None else case.evolution_generations
    record, on_progress = _reporter(case.name, settings, int(generations), log_lines=args.no_progress)
    with record:
        step.run(
            settings,
            step.Inputs(case=case, resume=args.resume),
            step.Outputs(
                logbook=Path(args.out_logbook),
                policy=Path(args.out_policy),
                checkpoint=None if args.checkpoint is None else Path(args.checkpoint),
            ),
            progress=not args.no_progress,
            on_progress=on_progress,
        )
    return 0
