"""``swarmkit check-case NAME``: check that a case study is usable by every tool
(:mod:`swarmkit.evaluate.check_case`).

By default: the declarations, the quick runs (5 robots, 1 s, both engines), then runs at the case's own
scale (its benchmark swarm size, duration and arena, in several start regions, densities and swarm sizes)
within ``--budget`` seconds, with a progress line on stderr. ``--quick``: the declarations and the quick runs
only. One line per check (``PASS``/``FAIL``/``SKIP`` with the reason), then a summary; exit status 1 when a
check failed, including a case module that fails to import or a case name that no module defines. A budget
spent before the end is no failure: the summary says what was not covered.
"""

from __future__ import annotations

import argparse
import sys
import time


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from swarmkit.evaluate.check_case import QUICK_DURATION, QUICK_ROBOTS
    from swarmkit.settings import add_settings_arguments
    from swarmkit.steps.check_case import Settings

    parser.add_argument(
        "case", help="case study: a built-in one (A, B1, B2, C) or one added with --case-module"
    )
    parser.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="override a controller parameter first (repeatable), e.g. --param decision_period=41",
    )
    parser.add_argument(
        "--robots",
        type=int,
        default=None,
        help=f"robots per run (default: the case's benchmark_robots; with --quick: {QUICK_ROBOTS})",
    )
    parser.add_argument(
        "--duration",
        type=float,
        default=None,
        help=f"simulated seconds per run (default: the case's duration; with --quick: {QUICK_DURATION:g})",
    )
    parser.add_argument(
        "--arena",
        default=None,
        help="arena of the runs at scale: square20 | square10 | random | wall file (default: the case's "
        "benchmark_arena)",
    )
    parser.add_argument(
        "--train-robots",
        type=int,
        default=None,
        help="the largest training swarm, for the runs of several swarm sizes (default: the case's "
        "train_max_robots)",
    )
    parser.add_argument("--seed", type=int, default=0, help="root seed of the runs' seeds (default: 0)")
    parser.add_argument(
        "--engine",
        action="append",
        choices=("numba", "pymunk"),
        default=[],
        help="run only this engine (repeatable; default: both)",
    )
    add_settings_arguments(parser, Settings)  # --quick, --budget SECONDS (the config's check_case section)
    parser.add_argument("--no-progress", action="store_true", help="no progress line on stderr")


class _ProgressLine:
    """One line on stderr, rewritten in place on a terminal; elsewhere (a log) a line per scenario and at
    most one every 30 s."""

    def __init__(self) -> None:
        self.tty = sys.stderr.isatty()
        self.last = ("", -1e9)
        self.width = 0

    def __call__(self, line: str) -> None:
        scenario, now = line.split(":", 2)[1], time.monotonic()
        if self.tty:
            sys.stderr.write("\r" + line.ljust(self.width))
            self.width = len(line)
        elif scenario != self.last[0] or now - self.last[1] >= 30:
            sys.stderr.write(line + "\n")
        else:
            return
        sys.stderr.flush()
        self.last = (scenario, now)

    def clear(self) -> None:
        """Blank the line on a terminal (a check's line is printed next)."""
        if self.tty and self.width:
            sys.stderr.write("\r" + " " * self.width + "\r")
            sys.stderr.flush()
            self.width = 0


def run(args: argparse.Namespace) -> int:
    from swarmkit.cli_steps import resolve_case
    from swarmkit.errors import SwarmkitError
    from swarmkit.evaluate.check_case import FAIL, PASS, SKIP, Check, check_case
    from swarmkit.settings import settings_from_args
    from swarmkit.steps.check_case import Settings

    settings = settings_from_args(Settings, args)
    args.quick, args.budget = settings.quick, settings.budget
    for flag, value in (("--robots", args.robots), ("--train-robots", args.train_robots)):
        if value is not None and value < 1:
            raise SwarmkitError(f"{flag} {value}: expected a whole number >= 1")
    if args.duration is not None and not args.duration > 0:
        raise SwarmkitError(f"--duration {args.duration:g}: expected a number of seconds > 0")
    if not args.budget > 0:
        raise SwarmkitError(f"--budget {args.budget:g}: expected a number of seconds > 0")
    if args.quick and (args.arena is not None or args.train_robots is not None):
        raise SwarmkitError("--arena and --train-robots set the runs at scale, which --quick leaves out")
    try:
        from swarmkit.cases import case_origin

        case = resolve_case(args)
        origin = case_origin(args.case)
    except SwarmkitError as exc:
        print(f"{FAIL} import: {exc}")
        print(f"check-case {args.case}: failed (the case could not be loaded)")
        return 1
    print(f"{PASS} import: case {case.name} from {origin}", flush=True)
    progress = None if args.no_progress or args.quick else _ProgressLine()

    def show(check: Check) -> None:
        if progress is not None:
            progress.clear()
        print(check.line(), flush=True)

    start = time.monotonic()
    try:
        checks = check_case(
            case,
            quick=args.quick,
            robots=args.robots,
            duration=args.duration,
            seed=args.seed,
            engines=args.engine,
            budget=args.budget,
            progress=progress,
            on_check=show,
            **({} if args.quick else {"arena": args.arena, "train_robots": args.train_robots}),
        )
    finally:
        if progress is not None:
            progress.clear()
    failed = [c for c in checks if c.status == FAIL]
    total = len(checks) + 1
    uncovered = [c.name for c in checks if c.status == SKIP and "budget" in c.detail]
    if not args.quick and case.simulable:
        took = time.monotonic() - start
        print(f"check-case {case.name}: took {took:.0f} s (the runs at scale: a budget of {args.budget:g} s)")
    if uncovered:
        print(
            f"check-case {case.name}: the {args.budget:g} s budget was spent before {len(uncovered)} "
            f"scenario(s) ran to the end, not covered: {', '.join(uncovered)} (--budget sets more time)"
        )
    if failed:
        print(f"check-case {case.name}: {len(failed)} of {total} checks failed")
        return 1
    what = "" if case.simulable else " (data-only: declarations only)"
    passed = total - sum(c.status != PASS for c in checks)
    if uncovered:
        print(f"check-case {case.name}: the {passed} checks that ran passed; {len(uncovered)} not covered")
    else:
        print(f"check-case {case.name}: all {passed} checks passed{what}")
    return 0
