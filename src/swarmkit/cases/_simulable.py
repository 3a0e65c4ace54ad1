"""The one check that a case can be simulated, and its one message (a data-only case cannot).

A data-only case (``CaseStudy.controller is None``: it declares its states, actions, labels and policy kind
only) gets its datasets from ``swarmkit import``; every step that needs a simulator (simulate, benchmark,
evolve, online, animate, compare-engines) calls :func:`require_simulable` before it writes anything, so the
user sees this sentence instead of an engine error about a controller named ``None``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from swarmkit.errors import SwarmkitError

if TYPE_CHECKING:
    from swarmkit.cases.base import CaseStudy


def data_only_message(name: str, step: str | None = None) -> str:
    """The sentence for a data-only case asked to simulate (``step``: the command, for the reader)."""
    what = f"{step}: " if step else ""
    return (
        f"{what}case {name!r} is data-only (no controller): it cannot be simulated; "
        "import its runs with swarmkit import"
    )


def require_simulable(case: CaseStudy, step: str | None = None) -> CaseStudy:
    """``case`` itself when swarmkit can simulate it; a SwarmkitError naming it when it is data-only."""
    if not case.simulable:
        raise SwarmkitError(data_only_message(case.name, step))
    return case
