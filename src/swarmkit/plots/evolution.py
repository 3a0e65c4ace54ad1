"""Figure of the evolutionary runs: mean population fitness per generation, standard against model-based
hybrid evolution (paper Fig. 11).

Input table (CSV or Parquet): ``variant`` ("standard" | "model-based"), ``seed`` (int), ``generation`` (int,
1-based), ``mean`` (population mean fitness); the ``max``, ``min`` and ``std`` columns of the statistics table
may be present and are not drawn.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.lines import Line2D
from matplotlib.ticker import FixedLocator, FuncFormatter, NullFormatter

from swarmkit.errors import SwarmkitError
from swarmkit.plots import _common as c

VARIANTS = ("standard", "model-based")


def generation_ticks(last: float) -> list[float]:
    """Generation numbers to label a log axis from 1 to ``last`` with: every one up to 10 generations, else
    1, 2, 5, 10, 20, 50... Why not matplotlib's log ticks: they read "10⁰, 2×10⁰" for generations that a
    reader counts in plain numbers."""
    if last <= 10:
        return [float(g) for g in range(1, int(last) + 1)]
    ticks, decade = [], 1
    while decade <= last:
        ticks += [float(m * decade) for m in (1, 2, 5) if m * decade <= last]
        decade *= 10
    return ticks


def plot_evolution(table: c.Tables, *, case: str, out: str | os.PathLike[str]) -> list[Path]:
    """One line per (variant, seed): model-based green solid (thick), standard grey dashed (thin), as the
    original; the generation axis is logarithmic, as the paper's caption notes.

    Standard runs are drawn first so the model-based lines lie on top.
    """
    df = c.require(table, ("seed", "generation", "mean"), ("variant",), what="evolution")
    df["variant"] = df["variant"].astype(str)
    c.check_values(df, "variant", VARIANTS)
    if (df["generation"] < 1).any():
        g = df.loc[df["generation"] < 1, "generation"].iloc[0]
        raise SwarmkitError(
            f"{c.source_of(df)}: column 'generation' holds {g}; expected 1-based generations (>= 1)"
        )
    style = {
        "standard": {"colors": c.GREY, "linestyles": "--", "linewidths": 1.2, "alpha": 0.9, "zorder": 2},
        "model-based": {"colors": c.OKABE_ITO["green"], "linestyles": "-", "linewidths": 2.2, "zorder": 3},
    }
    names = {"standard": "Standard", "model-based": "Model-based"}

    with c.style():
        fig, ax = c.new_figure()
        handles = []
        for v in ("standard", "model-based"):
            d = df[df["variant"] == v].sort_values(["seed", "generation"])
            if d.empty:
                continue
            segs = [
                np.column_stack([g["generation"].to_numpy(float), g["mean"].to_numpy(float)])
                for _, g in d.groupby("seed", sort=True)
            ]
            st = style[v]
            ax.add_collection(LineCollection(segs, **st))
            handles.append(
                Line2D(
                    [],
                    [],
                    color=st["colors"],
                    linestyle=st["linestyles"],
                    linewidth=st["linewidths"],
                    label=f"{names[v]} ({c.fmt_count(len(segs), 'run')})",
                )
            )
        ax.set_xscale("log")
        last = max(2.0, float(df["generation"].max()))
        ax.set_xlim(1.0, last)
        ax.xaxis.set_major_locator(FixedLocator(generation_ticks(last)))
        ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _pos: f"{v:g}"))
        ax.xaxis.set_minor_formatter(NullFormatter())
        lo, hi = float(df["mean"].min()), float(df["mean"].max())
        pad = 0.05 * (hi - lo) if hi > lo else max(abs(hi) * 0.05, 0.05)
        ax.set_ylim(lo - pad, hi + pad)
        ax.set_xlabel("Generation")
        ax.set_ylabel("Mean population fitness")
        c.set_title(fig, case, "standard and model-based evolution")
        # Below the axes: "best" placement does not see line collections and would cover the curves.
        fig.legend(handles=handles[::-1], loc="outside lower center", ncols=len(handles))
        return c.save(fig, out)
