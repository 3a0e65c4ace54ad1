"""The sim-to-sim figure: final fitness of each benchmark series under the numba engine and under pymunk,
side by side (one pair of boxes per series; the numba box plain, the pymunk box hatched).

Inputs: benchmark Parquet files (``swarmkit benchmark``), each simulated with one engine (read from its
``swarmkit.config``: absent = numba).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from swarmkit.plots import _common as c
from swarmkit.plots.benchmark import _colours, _ordered_series

ENGINE_LABEL = {"numba": "numba (points)", "pymunk": "pymunk (discs)"}
HATCH = {"numba": "", "pymunk": "//"}


def plot_sim2sim_box(
    files: Sequence[str | os.PathLike[str]], *, case: str, out: str | os.PathLike[str]
) -> list[Path]:
    """Box plots of F_g(T) per series and engine (quartiles, median, whiskers at 1.5 IQR, every run a dot)."""
    import pandas as pd
    from matplotlib.patches import Patch

    from swarmkit.evaluate.benchmark import final_fitness, read_benchmark
    from swarmkit.evaluate.sim2sim import benchmark_engine

    frames = []
    for path in files:
        last = final_fitness(read_benchmark(path))
        last["engine"] = benchmark_engine(path)
        frames.append(last)
    df = pd.concat(frames, ignore_index=True)
    series = _ordered_series(df)
    colour = _colours(series)
    engines = [e for e in ("numba", "pymunk") if (df["engine"] == e).any()]
    width = 0.36
    with c.style():
        fig, ax = c.new_figure((max(5.0, 2.0 * len(series) + 2.0), 4.6))
        ticks = []
        for k, s in enumerate(series, start=1):
            for j, engine in enumerate(engines):
                v = df.loc[(df["series"] == s) & (df["engine"] == engine), "fitness"].to_numpy(float)
                if v.size == 0:
                    continue
                p = k + (j - (len(engines) - 1) / 2) * (width + 0.06)
                bp = ax.boxplot(
                    [v],
                    positions=[p],
                    widths=width,
                    patch_artist=True,
                    showfliers=False,
                    medianprops={"color": "black", "linewidth": 2.0},
                )
                box = bp["boxes"][0]
                box.set_facecolor(colour[s])
                box.set_alpha(0.45 if engine == "numba" else 0.25)
                box.set_edgecolor("black")
                if engine == "pymunk":
                    box.set_hatch("//")
                jitter = ((np.arange(v.size) * 0.6180339887498949) % 1.0 - 0.5) * width * 0.7
                ax.scatter(p + jitter, v, s=8, color=colour[s], alpha=0.55, linewidths=0, zorder=3)
            ticks.append((k, s))
        ax.set_xticks([k for k, _ in ticks], [s for _, s in ticks])
        ax.grid(axis="x", visible=False)
        ax.set_xlabel("Policy")
        ax.set_ylabel("Final fitness $F_g(T)$")
        handles = [
            Patch(facecolor="white", edgecolor="k", hatch=HATCH[e], label=ENGINE_LABEL[e]) for e in engines
        ]
        ax.legend(handles=handles, loc="best")
        c.set_title(fig, case, "sim-to-sim: final fitness under both engines")
        return c.save(fig, out)
