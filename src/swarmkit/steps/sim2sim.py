"""The ``sim2sim`` and ``compare-engines`` steps (not in the paper; docs/reproduction.md): the same policies'
final fitness under the numba engine (the original's point robots) and the pymunk engine (rigid discs).

``sim2sim``: one case's table (CSV) and box plot from benchmark tables of both engines, or (``combine``) the
tables of several cases in one CSV. ``compare-engines``: reference policies simulated under both engines,
with Welch's t and Mann-Whitney per policy. The tables are computed by :mod:`swarmkit.evaluate.sim2sim`.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from swarmkit.cli_steps import CASE, THREADS, Arg, Call, StepCommand
from swarmkit.settings import setting

if TYPE_CHECKING:
    import pandas as pd

    from swarmkit.cases import CaseStudy

Path_ = str | os.PathLike[str]


@dataclass(frozen=True)
class Settings:
    """``swarmkit compare-engines``."""

    runs: int = setting(100, "runs per policy and engine")
    robots: int | None = setting(None, "swarm size")
    duration: float | None = setting(None, "simulated time T [s]")
    seed: int = setting(0, "root seed", config="root_seed", minimum=0)


def run_case(case: str, benchmarks: Sequence[Path_], table: Path_, figure: Path_ | None = None) -> list[Path]:
    """One case's sim-to-sim table from its benchmark files (the engine is read from each), and the box plot
    (``figure``: path without extension); the paths written."""
    from swarmkit.evaluate.sim2sim import sim2sim_table

    written = [write_sim2sim(table, sim2sim_table(case, benchmarks))]
    if figure is not None:
        from swarmkit.plots.sim2sim import plot_sim2sim_box

        written += plot_sim2sim_box(benchmarks, case=case, out=figure)
    return written


def run_combine(tables: Sequence[Path_], out: Path_) -> Path:
    """The sim-to-sim tables of several cases in one CSV (same columns, in the given order)."""
    return write_sim2sim(out, combine_sim2sim(tables))


def run_compare_engines(
    settings: Settings, case: CaseStudy, out: Path_, *, threads: int | None = None
) -> Path:
    """Reference policies of ``case`` under both engines, the same seeds; one CSV row per policy."""
    from swarmkit.errors import SwarmkitError
    from swarmkit.evaluate.sim2sim import engine_comparison
    from swarmkit.sim.case import require_simulable

    require_simulable(case, "compare-engines")
    s = settings
    if s.runs < 2:
        raise SwarmkitError(f"--runs {s.runs}: expected at least 2 runs per policy for the tests")
    table = engine_comparison(
        case,
        runs=s.runs,
        n_robots=s.robots if s.robots is not None else case.benchmark_robots,
        duration=s.duration if s.duration is not None else case.duration,
        root_seed=s.seed,
        processes=threads,
    )
    return write_sim2sim(out, table)


def write_sim2sim(path: Path_, table: pd.DataFrame) -> Path:
    """Write a sim-to-sim table as CSV, atomically."""
    from swarmkit.atomic import atomic_path

    with atomic_path(path) as tmp:
        table.to_csv(tmp, index=False, float_format="%.6g")
    return Path(path)


def combine_sim2sim(paths: Sequence[Path_]) -> pd.DataFrame:
    """Sim-to-sim tables (CSV, :func:`swarmkit.evaluate.sim2sim.sim2sim_table`'s columns) of cases, in
    order."""
    import pandas as pd

    from swarmkit.errors import SwarmkitError
    from swarmkit.evaluate.sim2sim import SIM2SIM_COLUMNS

    frames = []
    for path in paths:
        try:
            df = pd.read_csv(path)
        except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
            raise SwarmkitError(f"{path}: not a readable sim-to-sim table ({exc})") from None
        missing = [c for c in SIM2SIM_COLUMNS if c not in df.columns]
        if missing:
            raise SwarmkitError(f"{path}: sim-to-sim table lacks column(s) {', '.join(missing)}")
        frames.append(df[list(SIM2SIM_COLUMNS)])
    return pd.concat(frames, ignore_index=True)


def _sim2sim(step: object, c: Call) -> list[Path]:
    """``swarmkit sim2sim``: one case's table and box plot, or ``--combine`` the tables of several cases."""
    from swarmkit.errors import SwarmkitError

    x = c.extra
    if x["combine"]:
        if x["figure"] is not None:
            raise SwarmkitError("sim2sim --combine: --figure applies to one case's benchmark files only")
        run_combine(x["inputs"], x["out"])
        return []
    if not x["case"]:
        raise SwarmkitError("sim2sim: --case is required (or --combine for tables of several cases)")
    return run_case(x["case"], x["inputs"], x["out"], x["figure"])[1:]


def _compare(step: object, c: Call) -> Path:
    from swarmkit.sim.threads import set_threads

    set_threads(c.kwargs["threads"])
    return run_compare_engines(c.settings, c.extra["case"], c.extra["out"], **c.kwargs)


#: ``swarmkit sim2sim`` (swarmkit.cli_steps): the figure's paths written, one a line.
CLI = StepCommand(
    run_case,
    extra=(
        Arg(
            ("inputs",),
            "benchmark Parquet files (--combine: tables)",
            nargs="+",
            type=Path,
            metavar="FILE",
        ),
        Arg(("--case",), "case-study name (required unless --combine)"),
        Arg(("--out",), "output CSV table", required=True, type=Path),
        Arg(("--figure",), "also draw the box plot here (path without extension)", type=Path),
        Arg(("--combine",), "concatenate sim-to-sim tables (CSV) of several cases", action="store_true"),
    ),
    call=_sim2sim,
    report=lambda paths, c: map(str, paths),
)
#: ``swarmkit compare-engines``.
COMPARE_ENGINES = StepCommand(
    run_compare_engines,
    Settings,
    extra=(CASE, THREADS, Arg(("--out",), "output CSV file", required=True)),
    call=_compare,
)
