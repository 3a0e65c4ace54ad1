"""PageRank figures: the training model's PageRank of H and of E (paper Fig. 9) and the change of PageRank
under the optimised policy (Fig. 10).

Input tables (CSV or Parquet):

- original: ``state`` (int), ``label`` (str), ``pagerank_H``, ``pagerank_E``;
- change: ``state``, ``label``, ``delta`` (PageRank under the optimised policy minus under the training
  model), ``desired`` (bool).

States are drawn at their ids. With up to 16 states each tick also carries the state's label ("8: front"),
rotated; with more (case C's 30 food bins) ticks are thinned to every second id, as the original did, and the
labels are left out (they would not fit).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import matplotlib.colors as mcolors
import numpy as np
import pandas as pd

from swarmkit.errors import SwarmkitError
from swarmkit.plots import _common as c

#: Up to this many states, tick labels carry the state labels too.
MAX_LABELLED_STATES = 16


def _states(df: pd.DataFrame) -> pd.DataFrame:
    df = df.sort_values("state").reset_index(drop=True)
    if df["state"].duplicated().any():
        s = int(df.loc[df["state"].duplicated(), "state"].iloc[0])
        raise SwarmkitError(
            f"{c.source_of(df)}: state {s} appears more than once; expected one row per state"
        )
    df["state"] = df["state"].astype(int)
    df["label"] = df["label"].fillna("").astype(str)
    return df


def _figsize(n: int) -> tuple[float, float]:
    return (max(7.0, 0.45 * n + 1.0), 5.2) if n <= MAX_LABELLED_STATES else (8.0, 4.4)


def _state_ticks(ax: Any, df: pd.DataFrame) -> None:
    ids = df["state"].to_numpy()
    if len(ids) <= MAX_LABELLED_STATES:
        labels = [
            f"{s}: {lab}" if lab and lab != str(s) else str(s)
            for s, lab in zip(ids, df["label"], strict=True)
        ]
        ax.set_xticks(ids, labels, rotation=45, ha="right", rotation_mode="anchor")
    else:
        shown = ids[::2]
        ax.set_xticks(shown, [str(s) for s in shown])
        ax.set_xticks(ids, minor=True)
    ax.set_xlim(ids.min() - 0.7, ids.max() + 0.7)
    ax.grid(axis="x", visible=False)
    ax.set_xlabel("Local state")


def plot_pagerank_original(table: c.Tables, *, case: str, out: str | os.PathLike[str]) -> list[Path]:
    """PageRank of each local state under the training model's H alone and E alone (Fig. 9).

    Two overlapping bar series (alpha 0.5), as the original; each bar has an opaque outline in its own
    colour, so both heights can be read where the bars overlap and mix.
    """
    df = _states(
        c.require(table, ("state", "pagerank_H", "pagerank_E"), ("label",), what="pagerank-original")
    )
    ids = df["state"].to_numpy()
    with c.style():
        fig, ax = c.new_figure(_figsize(len(ids)))
        for col, colour, label in (("pagerank_H", "blue", "H only"), ("pagerank_E", "orange", "E only")):
            rgb = c.OKABE_ITO[colour]
            ax.bar(
                ids,
                df[col],
                width=0.8,
                color=mcolors.to_rgba(rgb, 0.5),
                edgecolor=rgb,
                linewidth=1.2,
                label=label,
            )
        _state_ticks(ax, df)
        ax.set_ylabel("PageRank")
        ax.set_ylim(bottom=0.0)
        c.set_title(fig, case, "PageRank of the training model's $H$ and $E$")
        ax.legend(loc="best")
        return c.save(fig, out)


def plot_pagerank_change(table: c.Tables, *, case: str, out: str | os.PathLike[str]) -> list[Path]:
    """Change of each state's PageRank from the training model to the optimised policy (Fig. 10).

    Desired states (S_des) green, transitional states blue (hatched as well, so the two differ without
    colour); with a ``tag`` column (as ``swarmkit verify`` writes it), states tagged "no information"
    (never seen in the training data) are grey. When every |Δ| is below 0.01 the values are multiplied by
    1000 and the y label says so; the original did this for case C only, by name.
    """
    df = _states(
        c.require(
            table, ("state", "delta"), ("label", "desired"), what="pagerank-change", optional_other=("tag",)
        )
    )
    desired = c.as_bool(df, "desired").copy()
    # States never observed in the training data carry no information (verify's tag): neither kind.
    no_info = (
        df["tag"].astype(str).eq("no information").to_numpy()
        if "tag" in df.columns
        else np.zeros(len(df), dtype=bool)
    )
    desired &= ~no_info
    transitional = ~desired & ~no_info
    ids = df["state"].to_numpy()
    delta = df["delta"].to_numpy(dtype=float)
    scaled = bool(np.all(np.abs(delta) < 0.01)) and bool(np.any(delta != 0))
    y = delta * 1000.0 if scaled else delta
    with c.style():
        fig, ax = c.new_figure(_figsize(len(ids)))
        if desired.any():
            ax.bar(ids[desired], y[desired], width=0.8, color=c.OKABE_ITO["green"], label="Desired")
        if transitional.any():
            ax.bar(
                ids[transitional],
                y[transitional],
                width=0.8,
                color=c.OKABE_ITO["blue"],
                hatch="//",
                edgecolor="white",
                linewidth=0,
                label="Transitional",
            )
        if no_info.any():
            ax.bar(
                ids[no_info], y[no_info], width=0.8, color=c.GREY, alpha=0.6, label="No information (unseen)"
            )
            # Their change is (close to) zero, so also mark where they are.
            ax.scatter(ids[no_info], np.zeros(int(no_info.sum())), marker="x", s=30, color=c.GREY, zorder=3)
        ax.axhline(0.0, color="black", linewidth=0.8)
        _state_ticks(ax, df)
        ax.set_ylabel("Δ PageRank (×1000)" if scaled else "Δ PageRank")
        c.set_title(fig, case, "change of PageRank under the optimised policy")
        ax.legend(loc="best")
        return c.save(fig, out)
