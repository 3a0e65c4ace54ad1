"""The figures swarmkit draws: name, paper figure number, caption and plotting function.

Why a registry: the ``swarmkit figure`` command, the Snakemake rules and the summary page
(:mod:`swarmkit.plots.summary`) must agree on what "learning-curve" is and which paper figure it
reproduces; they all read it from here. The registry names each function by module and name and imports
it only when called, so the CLI starts without loading matplotlib.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any


@dataclass(frozen=True)
class FigureSpec:
    """One figure family.

    Attributes:
        name: the command-line name ("learning-curve").
        paper_figure: its number in the paper (4..12).
        caption: a one-line caption for reports (the paper caption, shortened).
        target: ``"module:function"`` under :mod:`swarmkit.plots`; the function is
            ``function(data, *, case, out) -> list[Path]``, ``data`` one table or several (concatenated).
        cases: the case studies the paper shows it for (None: all of them).
    """

    name: str
    paper_figure: int
    caption: str
    target: str
    cases: tuple[str, ...] | None = None

    @property
    def function(self) -> Callable[..., list[Path]]:
        module, name = self.target.split(":")
        return getattr(importlib.import_module(f"swarmkit.plots.{module}"), name)


FIGURES: dict[str, FigureSpec] = {
    f.name: f
    for f in (
        FigureSpec(
            "learning-curve",
            4,
            "Correlation between predicted and real global fitness on the validation sets during learning",
            "model1:plot_learning_curve",
        ),
        FigureSpec(
            "prediction",
            5,
            "Global fitness predicted by Model 1 over one run, against the real fitness",
            "model1:plot_prediction",
        ),
        FigureSpec(
            "model-convergence",
            6,
            "Convergence of the transition model's probabilities over the training runs",
            "model2:plot_model_convergence",
        ),
        FigureSpec(
            "benchmark-box",
            7,
            "Final fitness of the PR-based, random and simulation-based (evolved) policies",
            "benchmark:plot_benchmark_box",
        ),
        FigureSpec(
            "benchmark-curves",
            8,
            "Fitness over time of the validation runs of the optimised policies (mean ± std)",
            "benchmark:plot_benchmark_curves",
        ),
        FigureSpec(
            "pagerank-original",
            9,
            "PageRank of the active model (H only) and the environment model (E only)",
            "pagerank:plot_pagerank_original",
        ),
        FigureSpec(
            "pagerank-change",
            10,
            "Change in PageRank from the training model to the optimised policy",
            "pagerank:plot_pagerank_change",
        ),
        FigureSpec(
            "evolution",
            11,
            "Standard evolution against model-based hybrid evolution (mean population fitness)",
            "evolution:plot_evolution",
        ),
        FigureSpec(
            "online",
            12,
            "Global fitness with online learning from a blank model (local and shared models)",
            "online:plot_online",
            cases=("A", "B1"),
        ),
    )
}

BY_NUMBER: dict[int, FigureSpec] = {f.paper_figure: f for f in FIGURES.values()}


def expected_for(case: str) -> list[FigureSpec]:
    """The figures the paper shows for ``case`` (an unknown case is expected to have every figure except
    those the paper restricts to named cases)."""
    return [f for f in FIGURES.values() if f.cases is None or case in f.cases]


def plot(name: str, inputs: Any, *, case: str, out: Any, **kw: Any) -> list[Path]:
    """Draw figure ``name`` (see :data:`FIGURES`)."""
    return FIGURES[name].function(inputs, case=case, out=out, **kw)
