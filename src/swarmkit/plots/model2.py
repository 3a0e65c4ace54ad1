"""Figure of Model 2, the transition model: convergence of its estimates over the training runs (Fig. 6).

Input table (CSV or Parquet): ``runs_seen`` (int), ``action`` (int, −1 = environment), ``from_state``,
``to_state``, ``diff`` (the estimate after ``runs_seen`` runs minus the final estimate). It can hold 10^5 to
10^6 rows, so all lines go into one :class:`~matplotlib.collections.LineCollection` per action (one draw
call, not one per line), rasterised inside the otherwise vector PDF to keep that file small.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure

from swarmkit.cases import CASES
from swarmkit.plots import _common as c

CONVERGENCE_NUMERIC = ("runs_seen", "action", "from_state", "to_state", "diff")


def _action_label(case: str, action: int) -> str:
    if action < 0:
        return "Environment (E)"
    cs = CASES.get(case)
    if cs is not None and action < cs.n_actions:
        return f"Action {action}: {cs.action_labels[action]}"
    return f"Action {action}"


def plot_model_convergence(table: c.Tables, *, case: str, out: str | os.PathLike[str]) -> list[Path]:
    """Difference between each transition probability's running estimate and its final value (Fig. 6).

    One thin line (alpha 0.3) per (action, from, to) entry, y clipped to (−1, 1) as in the paper. One panel
    per model (the environment E first, then each action; shared axes), because B1's nine overlapping
    models would be indistinguishable in one panel. The original drew action 0 only, although the caption
    speaks of "all transition probabilities in the action models".
    """
    df = c.require(table, CONVERGENCE_NUMERIC, what="model-convergence")
    act = df["action"].to_numpy(dtype=np.int64)
    fr = df["from_state"].to_numpy(dtype=np.int64)
    to = df["to_state"].to_numpy(dtype=np.int64)
    x = df["runs_seen"].to_numpy(dtype=float)
    y = df["diff"].to_numpy(dtype=float)
    order = np.lexsort((x, to, fr, act))
    act, fr, to, x, y = act[order], fr[order], to[order], x[order], y[order]
    # Start of every (action, from, to) run of rows: one line each.
    new = np.ones(len(act), dtype=bool)
    new[1:] = (act[1:] != act[:-1]) | (fr[1:] != fr[:-1]) | (to[1:] != to[:-1])
    starts = np.flatnonzero(new)
    ends = np.append(starts[1:], len(act))
    xy = np.column_stack([x, y])
    actions = np.unique(act)
    n_panels = len(actions)
    ncols = min(3, n_panels)
    nrows = -(-n_panels // ncols)

    with c.style():
        size = (7.0, 4.4) if n_panels == 1 else (3.3 * ncols + 0.6, 2.5 * nrows + 1.0)
        fig = Figure(figsize=size, dpi=c.DPI, layout="constrained")
        axes = fig.subplots(nrows, ncols, sharex=True, sharey=True, squeeze=False).ravel()
        for ax, a in zip(axes, actions, strict=False):
            sel = act[starts] == a
            segs = [xy[s:e] for s, e in zip(starts[sel], ends[sel], strict=True)]
            colour = c.OKABE_ITO["vermillion"] if a < 0 else c.OKABE_ITO["blue"]
            ax.add_collection(LineCollection(segs, colors=colour, linewidths=0.6, alpha=0.3, rasterized=True))
            ax.axhline(0.0, color="black", linewidth=0.8)
            ax.set_title(f"{_action_label(case, int(a))} ({c.fmt_count(len(segs), 'entry')})", fontsize=10)
        for ax in axes[n_panels:]:
            ax.set_visible(False)
        axes[0].set_xlim(*c.span(x.min(), x.max()))
        axes[0].set_ylim(-1.0, 1.0)
        if n_panels == 1:
            axes[0].set_xlabel("Training runs")
            axes[0].set_ylabel("Difference to final estimate")
        else:
            fig.supxlabel("Training runs", fontsize=11)
            fig.supylabel("Difference to final estimate", fontsize=11)
        c.set_title(
            fig, case, f"Model 2: convergence of {c.fmt_count(len(starts), 'transition probability')}"
        )
        return c.save(fig, out)
