"""The checks' common parts: a :class:`Check` (PASS, FAIL with its reason, or SKIP), how one is run, and
the list that hands each to a printer as it is made.

Why a module of its own: ``swarmkit check-case``'s quick checks (:mod:`swarmkit.evaluate.check_case`) and
its runs at the case's scale (:mod:`swarmkit.evaluate.check_at_scale`) both make Checks, and the first calls
the second: both import these from here, neither from the other's module.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

PASS, FAIL, SKIP = "PASS", "FAIL", "SKIP"


@dataclass(frozen=True)
class Check:
    name: str
    status: str  # PASS | FAIL | SKIP
    detail: str

    def line(self) -> str:
        return f"{self.status} {self.name}: {self.detail}"


class _Fail(Exception):
    """A check's failure, with its reason."""


def _run(name: str, fn: Callable[[], str]) -> Check:
    """One check: ``fn`` returns what passed, raises :class:`_Fail` (or anything else) for what failed."""
    try:
        return Check(name, PASS, fn())
    except _Fail as exc:
        return Check(name, FAIL, str(exc))
    except Exception as exc:  # noqa: BLE001 - a check reports whatever the case makes the tools raise
        return Check(name, FAIL, f"{type(exc).__name__}: {exc}")


#: The arrays of a simulation's result that the same seeds must give again, bit for bit.
ARRAYS = ("fitness", "log_fitness", "log_x", "log_y", "log_heading", "log_state", "counts", "n_decisions")


class _Checks(list):
    """A list of Checks that hands each one to ``on_check`` as it is added."""

    def __init__(self, on_check: Callable[[Check], None] | None):
        super().__init__()
        self.on_check = on_check

    def append(self, check: Check) -> None:
        super().append(check)
        if self.on_check is not None:
            self.on_check(check)

    def extend(self, checks: Any) -> None:
        for check in checks:
            self.append(check)


__all__ = ["ARRAYS", "FAIL", "PASS", "SKIP", "Check"]
