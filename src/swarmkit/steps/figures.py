"""The ``figure`` and ``summary`` steps: one paper figure (PNG + PDF) from result tables, and the summary page
(results/index.md) that shows every figure and Table 2 per case.

Which figures exist, their paper numbers and captions: :mod:`swarmkit.plots.registry` (the only list); the
plotting functions are in :mod:`swarmkit.plots`.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from swarmkit.settings import setting

Path_ = str | os.PathLike[str]


@dataclass(frozen=True)
class Settings:
    run_id: int | None = setting(None, "prediction only: the run to draw (None: the figure's choice)")


@dataclass(frozen=True)
class Inputs:
    #: The registry name of the figure ("learning-curve").
    name: str
    #: The case's name, shown in the title.
    case: str
    #: Input tables (CSV or Parquet), concatenated when several.
    tables: Sequence[Path_]


@dataclass(frozen=True)
class Outputs:
    #: Output path without extension (``.png`` and ``.pdf`` are written).
    stem: Path_


def run(settings: Settings, inputs: Inputs, outputs: Outputs) -> list[Path]:
    """Draw the figure; the paths written."""
    from swarmkit.errors import SwarmkitError
    from swarmkit.plots.registry import FIGURES

    if inputs.name not in FIGURES:
        raise SwarmkitError(f"unknown figure {inputs.name!r}; expected one of {', '.join(FIGURES)}")
    if settings.run_id is not None and inputs.name != "prediction":
        raise SwarmkitError(f"figure {inputs.name}: --run-id applies to the prediction figure only")
    tables = [Path(t) for t in inputs.tables]
    data = tables[0] if len(tables) == 1 else tables
    kw = {"run_id": settings.run_id} if settings.run_id is not None else {}
    return FIGURES[inputs.name].function(data, case=inputs.case, out=Path(outputs.stem), **kw)


def run_summary(results: Path_, out: Path_ | None = None) -> Path:
    """The summary page of a results folder (default ``<results>/index.md``)."""
    from swarmkit.plots.summary import write_index

    target = Path(out) if out else Path(results) / "index.md"
    return write_index(Path(results), target)
