"""The ``figure`` and ``summary`` steps: one paper figure (PNG + PDF) from result tables, and the summary page
(results/index.md) that shows every figure and Table 2 per case.

Which figures exist, their paper numbers and captions: :mod:`swarmkit.plots.registry` (the only list); the
plotting functions are in :mod:`swarmkit.plots`.
"""

from __future__ import annotations

import argparse
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from swarmkit.cli_steps import Arg, Call, StepCommand, arg
from swarmkit.settings import setting

Path_ = str | os.PathLike[str]


@dataclass(frozen=True)
class Settings:
    run_id: int | None = setting(None, "prediction only: the run to draw (None: the figure's choice)")


@dataclass(frozen=True)
class Inputs:
    #: The registry name of the figure ("learning-curve").
    name: str = arg("figure to draw (see below)", choices=lambda: _figures(), metavar="name")
    #: The case's name, shown in the title.
    case: str = arg("case-study name, shown in the title (e.g. B1)", flag="--case")
    #: Input tables (CSV or Parquet), concatenated when several.
    tables: Sequence[Path_] = arg(
        "input table(s), .csv or .parquet (concatenated)", nargs="+", type=Path, metavar="INPUT"
    )


@dataclass(frozen=True)
class Outputs:
    stem: Path_ = arg("output path without extension (.png and .pdf are written)", flag="--out", type=Path)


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


def _figures() -> Any:
    from swarmkit.plots.registry import FIGURES  # light (no matplotlib): the CLI's start-up stays fast

    return FIGURES


def _epilog(parser: argparse.ArgumentParser) -> None:
    """The figures, one a line, below the options of ``swarmkit figure --help``."""
    lines = [f"  {n:<18} Fig. {f.paper_figure}: {f.caption}" for n, f in _figures().items()]
    parser.formatter_class = argparse.RawDescriptionHelpFormatter
    parser.epilog = "figures:\n" + "\n".join(lines)


def _paths(paths: Sequence[Path], c: Call) -> list[str]:
    return [str(p) for p in paths]


#: ``swarmkit figure`` (swarmkit.cli_steps): the paths written, one a line.
CLI = StepCommand(run, Settings, Inputs, Outputs, report=_paths, configure=_epilog)
#: ``swarmkit summary``.
SUMMARY = StepCommand(
    run_summary,
    extra=(
        Arg(("--results",), "results folder (default: results)", default="results"),
        Arg(("--out",), "output Markdown file (default: RESULTS/index.md)"),
    ),
    call=lambda step, c: step(c.extra["results"], c.extra["out"]),
)
