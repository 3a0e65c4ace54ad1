"""Argument helpers shared by the sub-commands."""

from __future__ import annotations

import argparse

from swarmkit.cases import get_case
from swarmkit.cases.base import CaseStudy
from swarmkit.errors import SwarmkitError
from swarmkit.sim.threads import set_threads  # noqa: F401  (the commands' --threads)

#: The help of a case argument.
CASE_HELP = "case study (A, B1, B2, C, or one added with swarmkit --case-module)"


def add_case_arguments(parser: argparse.ArgumentParser, *, positional: bool = True) -> None:
    """CASE (positional, or ``--case``) and repeatable ``--param name=value`` parameter overrides."""
    if positional:
        parser.add_argument("case", help=CASE_HELP)
    else:
        parser.add_argument("--case", required=True, help=CASE_HELP)
    parser.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="override a controller parameter of the case (repeatable), e.g. --param decision_period=41",
    )


def resolve_case(args: argparse.Namespace) -> CaseStudy:
    """The case named by ``args.case`` with ``args.param`` overrides applied.

    Every command that calls this simulates the case, so a data-only case (no controller) is refused here,
    before the command writes anything (``swarmkit.cases._simulable``)."""
    from swarmkit.cases._simulable import require_simulable

    case = require_simulable(get_case(args.case))
    overrides: dict[str, float] = {}
    for item in args.param or []:
        name, sep, value = item.partition("=")
        if not sep or not name:
            raise SwarmkitError(f"--param {item!r}: expected NAME=VALUE")
        try:
            overrides[name.strip()] = float(value)
        except ValueError:
            raise SwarmkitError(f"--param {item!r}: value {value!r} is not a number") from None
    return case.with_params(**overrides) if overrides else case


def add_threads_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--threads", type=int, default=None, help="simulation threads (default: all cores)")
