"""``swarmkit check-case NAME``: check that a case study is usable by every tool
(:mod:`swarmkit.evaluate.check_case`).

One line per check (``PASS``/``FAIL``/``SKIP`` with the reason), then a summary; exit status 1 when a check
failed, including a case module that fails to import or a case name that no module defines.
"""

from __future__ import annotations

import argparse


def add_arguments(parser: argparse.ArgumentParser) -> None:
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
    parser.add_argument("--robots", type=int, default=5, help="robots per test run (default: 5)")
    parser.add_argument(
        "--duration", type=float, default=1.0, help="simulated seconds per test run (default: 1)"
    )
    parser.add_argument(
        "--engine",
        action="append",
        choices=("numba", "pymunk"),
        default=[],
        help="run only this engine (repeatable; default: both)",
    )


def run(args: argparse.Namespace) -> int:
    from swarmkit.cli_steps import resolve_case
    from swarmkit.errors import SwarmkitError
    from swarmkit.evaluate.check_case import FAIL, PASS, check_case

    if args.robots < 1 or not args.duration > 0:
        raise SwarmkitError("--robots must be >= 1 and --duration > 0")
    try:
        from swarmkit.cases import case_origin

        case = resolve_case(args)
        origin = case_origin(args.case)
    except SwarmkitError as exc:
        print(f"{FAIL} import: {exc}")
        print(f"check-case {args.case}: failed (the case could not be loaded)")
        return 1
    print(f"{PASS} import: case {case.name} from {origin}")
    checks = check_case(case, robots=args.robots, duration=args.duration, engines=args.engine)
    for check in checks:
        print(check.line(), flush=True)
    failed = [c for c in checks if c.status == FAIL]
    total = len(checks) + 1
    if failed:
        print(f"check-case {case.name}: {len(failed)} of {total} checks failed")
        return 1
    what = "" if case.simulable else " (data-only: declarations only)"
    print(f"check-case {case.name}: all {total - sum(c.status != PASS for c in checks)} checks passed{what}")
    return 0
