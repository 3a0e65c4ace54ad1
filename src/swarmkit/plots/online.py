"""Figure of online learning: F_g(t) of the runs that learn Model 2 while they run, with a local model per
robot or one model shared by the swarm (paper Fig. 12; case studies A and B1).

Input tables (CSV or Parquet): the online runs, ``variant`` ("local" | "shared"), ``run`` (int), ``time``
[s], ``fitness`` and, optionally, ``method`` ("exact" | "nelder-mead": one panel per method, side by side on
one F_g axis; ``swarmkit online``); and, optionally, benchmark tables (``series``, ``run``, ``time``,
``fitness``; ``swarmkit benchmark``) whose mean F_g at the end of the online runs is drawn as a dashed
reference line per series: the paper's caption compares with the evolved A policy (F_g ~ 3.0 at 200 s) and
the PR-optimised B1 policy (~ 2.5).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.collections import LineCollection
from matplotlib.lines import Line2D

from swarmkit.errors import SwarmkitError
from swarmkit.plots import _common as c

VARIANTS = ("local", "shared")
#: Red for local and blue for shared as the original (Okabe–Ito shades).
COLOUR = {"local": c.OKABE_ITO["vermillion"], "shared": c.OKABE_ITO["blue"]}
LABEL = {"local": "Local model", "shared": "Shared model"}
#: The mean lines: shared wide and solid underneath, local narrower, dashed and marked on top, so that where
#: the two means coincide (one run each, a tiny config) the shared line shows through the local one's gaps
#: and both stay visible; no offset, every line is drawn where its values are.
MEAN_STYLE: dict[str, dict[str, Any]] = {
    "shared": {"linewidth": 3.2, "linestyle": "-", "zorder": 3},
    "local": {"linewidth": 1.8, "linestyle": (0, (4, 2.5)), "marker": "o", "markersize": 4.5, "zorder": 3.5},
}
#: Markers on the local line: about this many per panel.
MARKS = 12
#: Panel order and titles of the methods (``online.method``).
METHODS = ("exact", "nelder-mead")
METHOD_TITLE = {"exact": "Exact optimiser (ours)", "nelder-mead": "10 Nelder–Mead iterations (the paper's)"}


#: Reference-line styles, one per benchmark series (cycled).
_REF_STYLES = (
    (c.OKABE_ITO["green"], (0, (5, 2))),
    (c.OKABE_ITO["purple"], (0, (1, 1.5))),
    ("#000000", (0, (3, 1, 1, 1))),
)


def _split(table: c.Tables) -> tuple[list[c.TableInput], list[c.TableInput]]:
    """(online tables, benchmark tables): a table with ``series`` and no ``variant`` is a reference."""
    parts = [table] if isinstance(table, pd.DataFrame | str | os.PathLike) else list(table)
    online, refs = [], []
    for p in parts:
        df = c.as_table(p)
        (refs if "series" in df.columns and "variant" not in df.columns else online).append(df)
    return online, refs


def _references(refs: list[c.TableInput], t_end: float) -> list[tuple[str, float, float, int]]:
    """(series, time, mean F_g, runs) per benchmark series, at the logged time nearest to ``t_end``."""
    if not refs:
        return []
    df = c.require(refs, ("run", "time", "fitness"), ("series",), what="online (reference benchmark)")
    out = []
    for series, g in df.groupby(df["series"].astype(str), sort=True):
        times = np.unique(g["time"].to_numpy(float).round(6))
        t = float(times[np.argmin(np.abs(times - t_end))])
        at = g[g["time"].to_numpy(float).round(6) == t]
        out.append((series, t, float(at["fitness"].mean()), int(at["run"].nunique())))
    return out


def plot_online(table: c.Tables, *, case: str, out: str | os.PathLike[str]) -> list[Path]:
    """One panel per method found (one unnamed panel for tables without ``method``): every run as a thin
    grey line (alpha 0.2); per variant the mean over its runs with a ±std band; a dashed line per reference
    benchmark series (its mean F_g at the online runs' end time), in every panel."""
    online, refs = _split(table)
    if not online:
        raise SwarmkitError("online: no online-learning table given (only benchmark tables)")
    df = c.require(
        online, ("run", "time", "fitness"), ("variant",), what="online", optional_other=("method",)
    )
    df["variant"] = df["variant"].astype(str)
    c.check_values(df, "variant", VARIANTS)
    if "method" in df.columns:
        df["method"] = df["method"].astype(str)
        c.check_values(df, "method", METHODS)
        panels = [m for m in METHODS if (df["method"] == m).any()]
    else:
        df["method"] = ""
        panels = [""]
    references = _references(refs, float(df["time"].max()))

    with c.style():
        fig, ax0 = c.new_figure((5.6 * len(panels) + 1.4 * (len(panels) == 1), 5.4))
        axes = [ax0]
        if len(panels) > 1:
            fig.delaxes(ax0)
            axes = list(fig.subplots(1, len(panels), sharey=True))
            ax0 = axes[0]
        handles: dict[str, Any] = {}
        for ax, method in zip(axes, panels, strict=True):
            d_m = df[df["method"] == method]
            segs = [
                np.column_stack([g["time"].to_numpy(float), g["fitness"].to_numpy(float)])
                for _, g in d_m.sort_values(["variant", "run", "time"]).groupby(["variant", "run"], sort=True)
            ]
            ax.add_collection(LineCollection(segs, colors=c.GREY, linewidths=0.8, alpha=0.2, zorder=1))
            for v in VARIANTS:
                d = d_m[d_m["variant"] == v]
                if d.empty:
                    continue
                st = c.mean_std_by_time(d)
                t, m, sd = st["time"].to_numpy(), st["mean"].to_numpy(), st["std"].to_numpy()
                ax.fill_between(t, m - sd, m + sd, color=COLOUR[v], alpha=0.2, linewidth=0, zorder=2)
                style = dict(MEAN_STYLE[v])
                if "marker" in style:
                    style["markevery"] = max(1, len(t) // MARKS)
                (line,) = ax.plot(t, m, color=COLOUR[v], **style)
                line.set_label(f"{LABEL[v]} ({c.fmt_count(d['run'].nunique(), 'run')})")
                handles.setdefault(line.get_label(), line)
            for k, (series, t_ref, value, n_ref) in enumerate(references):
                colour, dash = _REF_STYLES[k % len(_REF_STYLES)]
                line = ax.axhline(value, color=colour, linestyle=dash, linewidth=1.6, zorder=4)
                line.set_label(f"{series} policy: mean $F_g$ at {t_ref:g} s ({c.fmt_count(n_ref, 'run')})")
                handles.setdefault(line.get_label(), line)
            t = d_m["time"].to_numpy(float)
            ax.set_xlim(*c.span(min(0.0, t.min()), t.max()))
            ax.set_xlabel("Time [s]")
            if method:
                ax.set_title(METHOD_TITLE[method], fontsize="medium")
        grey = Line2D([], [], color=c.GREY, linewidth=0.8, alpha=0.6, label="Individual runs")
        ordered = [h for h in handles.values() if "policy:" not in h.get_label()] + [grey]
        ordered += [h for h in handles.values() if "policy:" in h.get_label()]
        f = np.concatenate([df["fitness"].to_numpy(float), [v for _, _, v, _ in references]])
        pad = 0.05 * (f.max() - f.min()) if f.max() > f.min() else 0.1
        ax0.set_ylim(f.min() - pad, f.max() + pad)
        ax0.set_ylabel("Fitness $F_g(t)$")
        for ax in axes[1:]:
            ax.tick_params(labelleft=False)
        c.set_title(fig, case, "online learning from a blank model (mean ± std)")
        # below the axes: inside, it hides the reference lines or the bands, whichever case it is
        fig.legend(
            handles=ordered,
            loc="outside lower center",
            ncol=2 if len(panels) == 1 else 3,
            fontsize="small",
            frameon=False,
        )
        return c.save(fig, out)
