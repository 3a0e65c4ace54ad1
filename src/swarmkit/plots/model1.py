"""Figures of Model 1, the micro-macro network: the learning curve (paper Fig. 4) and one prediction (Fig. 5).

Input tables (CSV or Parquet):

- learning curve: ``runs_seen`` (int), ``set`` (str: "VS1", "VS2", "VS3", or for the other case's network
  "VS1 (B2 model)"), ``mean``, ``std`` (Pearson correlation over the validation runs), ``n_runs``,
  ``n_constant_excluded``;
- prediction: ``time`` [s], ``true``, ``predicted`` for one validation run, optionally ``run_id``.
"""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.lines import Line2D

from swarmkit.errors import SwarmkitError
from swarmkit.plots import _common as c

LEARNING_NUMERIC = ("runs_seen", "mean", "std", "n_runs", "n_constant_excluded")
PREDICTION_NUMERIC = ("time", "true", "predicted")
#: Column names of swarmkit.model1.estimator.sample_prediction's table, read as the contract's.
PREDICTION_ALIASES = {"F_true": "true", "F_pred": "predicted"}

#: "VS1 (B2 model)" -> ("VS1", "B2 model"): the validation set and the network it was evaluated with.
_CROSS = re.compile(r"^(?P<base>.*?)\s*\((?P<model>[^()]*)\)\s*$")
#: Line styles for the networks of other case studies, in order of appearance (own network: solid).
_CROSS_STYLES = ("--", ":", "-.")


def _split_set(name: str) -> tuple[str, str | None]:
    m = _CROSS.match(name)
    return (m["base"], m["model"]) if m else (name, None)


def plot_learning_curve(tables: c.Tables, *, case: str, out: str | os.PathLike[str]) -> list[Path]:
    """Correlation of Model 1's prediction with the real F_g on the validation sets, against training runs
    seen (paper Fig. 4).

    One line per validation set (the mean over its runs) with a ±std band (alpha 0.2). The colour is the
    validation set's, the line style the network's: solid for this case's own network, dashed for another
    case's ("VS1 (B2 model)"), so the interchangeability of the B1 and B2 networks the paper points out reads
    as a solid and a dashed line of the same colour lying on top of each other. The legend gives the number
    of runs behind each line at the end of training and how many constant-F_g runs were left out (their
    correlation is undefined; the original counted them as 1.0).
    """
    df = c.require(tables, LEARNING_NUMERIC, ("set",), what="learning-curve", nullable=("mean", "std"))
    df["set"] = df["set"].astype(str)
    dup = df[df.duplicated(["set", "runs_seen"], keep=False)]
    if len(dup):
        row = dup.iloc[0]
        files = ", ".join(sorted(set(dup.loc[dup["set"] == row["set"], "_source"])))
        raise SwarmkitError(
            f"{files}: set {row['set']!r} has more than one row for runs_seen={int(row['runs_seen'])}; "
            "expected one row per (set, runs_seen)"
        )

    sets = list(dict.fromkeys(df["set"]))  # order of appearance: the producer's order
    bases = sorted({_split_set(s)[0] for s in sets}, key=c.natural_key)
    models = list(dict.fromkeys(m for s in sets if (m := _split_set(s)[1]) is not None))
    colour = {b: c.CYCLE[i % len(c.CYCLE)] for i, b in enumerate(bases)}
    dashes = {m: _CROSS_STYLES[i % len(_CROSS_STYLES)] for i, m in enumerate(models)}
    order = sorted(
        sets, key=lambda s: (models.index(m) + 1 if (m := _split_set(s)[1]) else 0, c.natural_key(s))
    )

    own = [s for s in order if _split_set(s)[1] is None]
    rows = max(len(own), len(order) - len(own)) if len(own) < len(order) else (len(order) + 1) // 2
    with c.style():
        # a cross-case legend's two columns of long labels need 0.8 in more than the standard width
        width = c.FIGSIZE[0] + (0.8 if len(own) < len(order) else 0.0)
        fig, ax = c.new_figure((width, c.FIGSIZE[1] + 0.22 * rows))
        lo = -0.1
        for name in order:
            d = df[df["set"] == name].sort_values("runs_seen")
            base, model = _split_set(name)
            x = d["runs_seen"].to_numpy(dtype=float)
            m = d["mean"].to_numpy(dtype=float)
            s = d["std"].to_numpy(dtype=float)
            last = d.iloc[-1]
            excl = int(last["n_constant_excluded"])
            label = f"{name} (n = {int(last['n_runs'])}" + (f"; {excl} constant excluded)" if excl else ")")
            col = colour[base]
            ax.fill_between(x, m - s, m + s, color=col, alpha=0.2, linewidth=0)
            ax.plot(x, m, color=col, linestyle=dashes[model] if model else "-", linewidth=1.8, label=label)
            if np.isfinite(m - s).any():
                lo = min(lo, float(np.nanmin(m - s)) - 0.05)
        ax.set_ylim(max(lo, -1.05), 1.05)
        ax.set_xlim(*c.span(df["runs_seen"].min(), df["runs_seen"].max()))
        ax.axhline(0.0, color="black", linewidth=0.6, alpha=0.5)
        ax.set_xlabel("Training runs seen")
        ax.set_ylabel("Correlation (Pearson)")
        c.set_title(fig, case, "Model 1: correlation with the real $F_g$ during learning")
        _legend_below(fig, ax, order, rows)
        return c.save(fig, out)


def _legend_below(fig: Any, ax: Any, order: list[str], rows: int) -> None:
    """The legend under the axes, where it covers no line: two columns, this case's network on the left and
    another case's on the right (each padded to the longer), so a cross-case legend is as wide as the axes
    and never half the figure beside it."""
    handles, labels = ax.get_legend_handles_labels()
    entries = list(zip(handles, labels, strict=True))
    own = [e for e, name in zip(entries, order, strict=True) if _split_set(name)[1] is None]
    cross = [e for e, name in zip(entries, order, strict=True) if _split_set(name)[1] is not None]
    blank = (Line2D([], [], linestyle="none"), "")
    if cross:
        entries = own + [blank] * (rows - len(own)) + cross + [blank] * (rows - len(cross))
    title = "Validation set (mean ± std)" + ("; dashed: another case's network" if cross else "")
    fig.legend(
        [h for h, _ in entries],
        [lab for _, lab in entries],
        loc="outside lower center",
        ncols=1 if len(entries) == 1 else 2,
        title=title,
        frameon=False,
        handlelength=1.6,
        columnspacing=1.2,
    )


def plot_prediction(
    table: c.Tables,
    *,
    case: str,
    out: str | os.PathLike[str],
    run_id: int | None = None,
) -> list[Path]:
    """Model 1's prediction of F_g(t) against the real F_g(t) over one validation run (paper Fig. 5).

    The table holds one run; when it holds several (a ``run_id`` column with more than one value), pass
    ``run_id`` to choose. The Pearson correlation of the two curves is shown in the legend, since that is
    the number Fig. 4 averages. ``F_true``/``F_pred`` (the column names of
    :func:`swarmkit.model1.estimator.sample_prediction`) are read as ``true``/``predicted``.
    """
    d = c.require(
        table, PREDICTION_NUMERIC, what="prediction", optional_numeric=("run_id",), aliases=PREDICTION_ALIASES
    )
    src = c.source_of(d)
    has_run = "run_id" in d.columns
    if run_id is not None and not has_run:
        raise SwarmkitError(f"{src}: run_id={run_id} was asked for but the table has no 'run_id' column")
    if has_run:
        ids = sorted(pd.unique(d["run_id"]).tolist())
        if run_id is None:
            if len(ids) > 1:
                shown = ", ".join(str(int(i)) for i in ids[:10]) + (", ..." if len(ids) > 10 else "")
                raise SwarmkitError(
                    f"{src}: the prediction table holds {len(ids)} runs ({shown}); choose one with run_id"
                )
            run_id = int(ids[0])
        elif run_id not in ids:
            raise SwarmkitError(f"{src}: no rows with run_id={run_id}; the table holds runs {ids[:10]}")
        d = d[d["run_id"] == run_id]
    d = d.sort_values("time")
    t = d["time"].to_numpy(dtype=float)
    true = d["true"].to_numpy(dtype=float)
    pred = d["predicted"].to_numpy(dtype=float)
    r = np.corrcoef(true, pred)[0, 1] if len(d) > 1 and true.std() > 0 and pred.std() > 0 else np.nan

    with c.style():
        fig, ax = c.new_figure()
        ax.plot(t, true, color=c.OKABE_ITO["blue"], linewidth=2.0, label="Real")
        ax.plot(
            t,
            pred,
            color=c.OKABE_ITO["vermillion"],
            linewidth=2.0,
            linestyle="--",
            label="Predicted (Model 1)",
        )
        ax.set_xlabel("Time [s]")
        ax.set_ylabel("Global fitness $F_g$")
        ax.set_xlim(*c.span(t.min(), t.max()))
        what = "Model 1 prediction over one validation run"
        c.set_title(fig, case, what + (f" (run {run_id})" if run_id is not None else ""))
        handles, labels = ax.get_legend_handles_labels()
        rtext = f"Pearson r = {r:.3f}" if np.isfinite(r) else "Pearson r undefined (constant curve)"
        handles.append(Line2D([], [], linestyle="none"))
        labels.append(rtext)
        ax.legend(handles, labels, loc="best")
        return c.save(fig, out)
