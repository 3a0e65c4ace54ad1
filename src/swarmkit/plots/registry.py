"""The figures swarmkit draws: name, paper figure number, caption and plotting function.

Why a registry: the ``swarmkit figure`` command, the Snakemake rules and the summary page
(:mod:`swarmkit.plots.summary`) must agree on what "learning-curve" is and which paper figure it
reproduces; they all read it from here. The registry names each function by module and name and imports
it only when called, so the CLI starts without loading matplotlib.

The workflow's figure rule (``workflow/rules/figures.smk``) draws one file stem per entry
(:attr:`FigureSpec.stem`, e.g. ``fig4_learning_curve``) with the entry's ``report`` text as its caption in
Snakemake's report; adding a figure is one entry here (see docs/design.md, "How to add a figure").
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
        report: the longer caption of Snakemake's report (reStructuredText).
    """

    name: str
    paper_figure: int
    caption: str
    target: str
    cases: tuple[str, ...] | None = None
    report: str = ""

    @property
    def stem(self) -> str:
        """The file stem of the figure in ``results/<case>/figures/`` (``fig4_learning_curve``)."""
        return f"fig{self.paper_figure}_{self.name.replace('-', '_')}"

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
            report=(
                "**Figure 4 (paper).** Learning curve of Model 1: mean Pearson correlation (band: ± one "
                "standard deviation over runs) between predicted and true global fitness on every run of the "
                "validation sets VS1 (square20), VS2 (square10) and VS3 (random rooms), against the number of"
                " training runs seen. Runs with constant F_g are excluded (their count is in the "
                "learning-curve table)."
            ),
        ),
        FigureSpec(
            "prediction",
            5,
            "Global fitness predicted by Model 1 over one run, against the real fitness",
            "model1:plot_prediction",
            report=(
                "**Figure 5 (paper).** One validation run (VS1): the true global fitness F_g(t) and Model 1's"
                " prediction from the robots' local-state distribution P_s(t)."
            ),
        ),
        FigureSpec(
            "model-convergence",
            6,
            "Convergence of the transition model's probabilities over the training runs",
            "model2:plot_model_convergence",
            report=(
                "**Figure 6 (paper).** Convergence of Model 2: every estimated transition probability after i"
                " training runs minus its final estimate (all actions and the environment matrix)."
            ),
        ),
        FigureSpec(
            "benchmark-box",
            7,
            "Final fitness of the PR-based (ours and the paper's method), random and simulation-based "
            "(evolved) policies",
            "benchmark:plot_benchmark_box",
            report=(
                "**Figure 7 (paper).** Final global fitness F_g(T) of random policies, of the "
                'PageRank-optimised policy ("PR-based": the configured optimiser, with blind spots pinned '
                "to the training policy by default), of the policy of the paper's method "
                '("PR-based (paper\'s method)": the genetic algorithm, every state optimised, nothing '
                'pinned) and of the evolved policy ("Simulation-based"), benchmark swarm size, square20.'
            ),
        ),
        FigureSpec(
            "benchmark-curves",
            8,
            "Fitness over time of the validation runs of the optimised policies (mean ± std)",
            "benchmark:plot_benchmark_curves",
            report=(
                "**Figure 8 (paper).** Global fitness F_g(t) over time, mean ± one standard deviation over "
                "the benchmark runs."
            ),
        ),
        FigureSpec(
            "pagerank-original",
            9,
            "PageRank of the active model (H only) and the environment model (E only)",
            "pagerank:plot_pagerank_original",
            report=(
                "**Figure 9 (paper).** PageRank of every local state under the training model, from H only "
                "(the robots' own actions) and from E only (the environment)."
            ),
        ),
        FigureSpec(
            "pagerank-change",
            10,
            "Change in PageRank from the training model to the optimised policy",
            "pagerank:plot_pagerank_change",
            report=(
                "**Figure 10 (paper).** Change in PageRank of every local state from the training model to "
                "the optimised policy; desired states in green, transitional states in blue."
            ),
        ),
        FigureSpec(
            "evolution",
            11,
            "Standard evolution against model-based hybrid evolution (mean population fitness)",
            "evolution:plot_evolution",
            report=(
                "**Figure 11 (paper).** Mean population fitness per generation of the standard "
                "(simulation-based) evolution and of the model-based hybrid evolution, several independent "
                "seeds each, logarithmic generation axis."
            ),
        ),
        FigureSpec(
            "online",
            12,
            "Global fitness with online learning from a blank model (local and shared models)",
            "online:plot_online",
            cases=("A", "B1"),
            report=(
                "**Figure 12 (paper).** Global performance with online learning during a single run, with no "
                "initial transition model: mean (band: ± one standard deviation) and the individual runs."
            ),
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
