"""The settings of ``swarmkit check-case`` (:mod:`swarmkit.commands.check_case`; the checks themselves:
:mod:`swarmkit.evaluate.check_case`): how far the check goes, on the command line and in the workflow's
``check_case`` rule (``check_case.quick``, ``check_case.budget`` in the config), which runs it before every
job of a case that swarmkit does not ship."""

from __future__ import annotations

from dataclasses import dataclass

from swarmkit.evaluate.check_case import DEFAULT_BUDGET, QUICK_DURATION, QUICK_ROBOTS
from swarmkit.settings import setting


@dataclass(frozen=True)
class Settings:
    quick: bool = setting(
        False,
        f"only the declarations and the quick runs ({QUICK_ROBOTS} robots, {QUICK_DURATION:g} s per engine), "
        "not the runs at the case's own scale",
        config="check_case.quick",
    )
    budget: float = setting(
        DEFAULT_BUDGET,
        "wall-clock seconds for the runs at the case's own scale, after the quick runs; when spent, the "
        "check stops and says what it did not cover",
        config="check_case.budget",
        metavar="SECONDS",
        exclusive_minimum=0,
    )
