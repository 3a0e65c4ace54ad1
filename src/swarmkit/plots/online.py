"""Figure of online learning: F_g(t) of the runs that learn Model 2 while they run, with a local model per
robot or one model shared by the swarm (paper Fig. 12; case studies A and B1).

Input table (CSV or Parquet): ``variant`` ("local" | "shared"), ``run`` (int), ``time`` [s], ``fitness``.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.lines import Line2D

from swarmkit.plots import _common as c

VARIANTS = ("local", "shared")
#: Red for local and blue for shared as the original (Okabe–Ito shades).
COLOUR = {"local": c.OKABE_ITO["vermillion"], "shared": c.OKABE_ITO["blue"]}
LABEL = {"local": "Local model", "shared": "Shared model"}


def plot_online(table: c.Tables, *, case: str, out: str | os.PathLike[str]) -> list[Path]:
    """Every run as a thin grey line (alpha 0.2); per variant the mean over its runs with a ±std band."""
    df = c.require(table, ("run", "time", "fitness"), ("variant",), what="online")
    df["variant"] = df["variant"].astype(str)
    c.check_values(df, "variant", VARIANTS)

    with c.style():
        fig, ax = c.new_figure()
        segs = [
            np.column_stack([g["time"].to_numpy(float), g["fitness"].to_numpy(float)])
            for _, g in df.sort_values(["variant", "run", "time"]).groupby(["variant", "run"], sort=True)
        ]
        ax.add_collection(LineCollection(segs, colors=c.GREY, linewidths=0.8, alpha=0.2, zorder=1))
        handles = []
        for v in VARIANTS:
            d = df[df["variant"] == v]
            if d.empty:
                continue
            st = c.mean_std_by_time(d)
            t, m, sd = st["time"].to_numpy(), st["mean"].to_numpy(), st["std"].to_numpy()
            ax.fill_between(t, m - sd, m + sd, color=COLOUR[v], alpha=0.2, linewidth=0, zorder=2)
            (line,) = ax.plot(t, m, color=COLOUR[v], linewidth=2.2, zorder=3)
            line.set_label(f"{LABEL[v]} ({c.fmt_count(d['run'].nunique(), 'run')})")
            handles.append(line)
        handles.append(Line2D([], [], color=c.GREY, linewidth=0.8, alpha=0.6, label="Individual runs"))
        t = df["time"].to_numpy(float)
        f = df["fitness"].to_numpy(float)
        ax.set_xlim(*c.span(min(0.0, t.min()), t.max()))
        pad = 0.05 * (f.max() - f.min()) if f.max() > f.min() else 0.1
        ax.set_ylim(f.min() - pad, f.max() + pad)
        ax.set_xlabel("Time [s]")
        ax.set_ylabel("Fitness $F_g(t)$")
        c.set_title(fig, case, "online learning from a blank model (mean ± std)")
        ax.legend(handles=handles, loc="best")
        return c.save(fig, out)
