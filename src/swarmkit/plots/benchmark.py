"""Figures of the benchmarks: final fitness box plots (paper Fig. 7) and F_g(t) of the runs (Fig. 8).

Input tables (CSV or Parquet):

- box plots: ``series`` ("Random", "PR-based", "PR-based (paper's method)", "Simulation-based"; any may be
  absent), ``fitness`` (F_g(T));
- curves: ``series``, ``run`` (int), ``time`` [s], ``fitness`` (F_g(t)).

The series names are the paper's captions ("PR-based", "Simulation-based"); the original's tick labels were
"PR" and "Evolved". "PR-based (paper's method)" is the paper's GA without pinned blind spots, beside our
PR-based policy (docs/optimisation.md). Other series names are accepted and drawn after these.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pandas as pd

from swarmkit.plots import _common as c

SERIES_ORDER = ("Random", "PR-based", "PR-based (paper's method)", "Simulation-based")
#: PR-based blue and evolved red as the original (Okabe–Ito shades), random grey.
SERIES_COLOUR = {
    "Random": c.GREY,
    "PR-based": c.OKABE_ITO["blue"],
    "PR-based (paper's method)": c.OKABE_ITO["sky"],
    "Simulation-based": c.OKABE_ITO["vermillion"],
}
_EXTRA = (c.OKABE_ITO["green"], c.OKABE_ITO["purple"], c.OKABE_ITO["orange"], c.OKABE_ITO["yellow"])


def _ordered_series(df: pd.DataFrame) -> list[str]:
    present = list(dict.fromkeys(df["series"]))
    return [s for s in SERIES_ORDER if s in present] + [s for s in present if s not in SERIES_ORDER]


def _colours(series: list[str]) -> dict[str, str]:
    extra = iter(_EXTRA * (len(series) // len(_EXTRA) + 1))
    return {s: SERIES_COLOUR[s] if s in SERIES_COLOUR else next(extra) for s in series}


def plot_benchmark_box(table: c.Tables, *, case: str, out: str | os.PathLike[str]) -> list[Path]:
    """Box plots of the final fitness F_g(T) per series, in the order Random, PR-based, Simulation-based.

    Boxes: quartiles and median, whiskers at 1.5 IQR (matplotlib's default, as the original's
    ``plt.boxplot``). Every run is also drawn as a faint point, spread sideways by a fixed (not random)
    sequence so the figure is reproducible; the number of runs is under each box.

    Each row is one run's F_g(T); a table that also has ``run`` and ``time`` columns (the F_g(t) table of
    the benchmark step, the input of Fig. 8) is reduced to each run's last sample first, so both figures
    can be drawn from the same files.
    """
    df = c.require(table, ("fitness",), ("series",), what="benchmark-box", optional_numeric=("run", "time"))
    df["series"] = df["series"].astype(str)
    if "run" in df.columns and "time" in df.columns:
        df = df.sort_values("time", kind="stable").groupby(["_source", "series", "run"], sort=True).tail(1)
    series = _ordered_series(df)
    colour = _colours(series)
    data = [df.loc[df["series"] == s, "fitness"].to_numpy(dtype=float) for s in series]

    with c.style():
        fig, ax = c.new_figure((max(5.0, 1.6 * len(series) + 2.0), 4.6))
        pos = np.arange(1, len(series) + 1)
        bp = ax.boxplot(
            data,
            positions=pos,
            widths=0.55,
            patch_artist=True,
            showfliers=False,
            medianprops={"color": "black", "linewidth": 2.0},
        )
        for patch, s in zip(bp["boxes"], series, strict=True):
            patch.set_facecolor(colour[s])
            patch.set_alpha(0.45)
            patch.set_edgecolor("black")
        for p, v, s in zip(pos, data, series, strict=True):
            k = np.arange(len(v))
            jitter = ((k * 0.6180339887498949) % 1.0 - 0.5) * 0.35  # golden-ratio sequence: even, fixed
            ax.scatter(p + jitter, v, s=10, color=colour[s], alpha=0.6, linewidths=0, zorder=3)
        ax.set_xticks(pos, [f"{s}\n(n = {len(v)})" for s, v in zip(series, data, strict=True)])
        ax.grid(axis="x", visible=False)
        ax.set_xlabel("Policy")
        ax.set_ylabel("Final fitness $F_g(T)$")
        c.set_title(fig, case, "final fitness of the benchmark runs")
        return c.save(fig, out)


def plot_benchmark_curves(table: c.Tables, *, case: str, out: str | os.PathLike[str]) -> list[Path]:
    """Mean ± std of F_g(t) over the runs of each series (paper Fig. 8), one colour per series.

    The original drew no legend; this one names each series and its number of runs.
    """
    df = c.require(table, ("run", "time", "fitness"), ("series",), what="benchmark-curves")
    df["series"] = df["series"].astype(str)
    series = _ordered_series(df)
    colour = _colours(series)

    with c.style():
        fig, ax = c.new_figure()
        t_min, t_max = np.inf, -np.inf
        for s in series:
            d = df[df["series"] == s]
            st = c.mean_std_by_time(d)
            t = st["time"].to_numpy()
            m, sd = st["mean"].to_numpy(), st["std"].to_numpy()
            n = d["run"].nunique()
            ax.fill_between(t, m - sd, m + sd, color=colour[s], alpha=0.2, linewidth=0)
            ax.plot(t, m, color=colour[s], linewidth=2.0, label=f"{s} ({c.fmt_count(n, 'run')})")
            t_min, t_max = min(t_min, t.min()), max(t_max, t.max())
        ax.set_xlim(*c.span(min(0.0, t_min), t_max))
        ax.set_xlabel("Time [s]")
        ax.set_ylabel("Fitness $F_g(t)$")
        c.set_title(fig, case, "fitness over time of the benchmark runs (mean ± std)")
        ax.legend(loc="best")
        return c.save(fig, out)
