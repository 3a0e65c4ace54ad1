"""Judging a Model 1 on runs: the per-run Pearson correlation of Fig. 4, the case checks of an evaluation, and
the one run that Fig. 5 draws. Split from :mod:`swarmkit.model1.estimator` (which re-exports these names) so
that the estimator holds the model and its training only."""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from swarmkit.data.runs import RunSet
from swarmkit.errors import SwarmkitError

if TYPE_CHECKING:
    from swarmkit.model1.estimator import MicroMacroModel


def pearson_per_run(pred: np.ndarray, true: np.ndarray, offsets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pearson correlation of prediction and truth within each run of a stacked series.

    Args:
        pred, true: (n,) predictions and true F_g of all runs, stacked.
        offsets: (n_runs + 1,) start of each run in the stack, last entry n.

    Returns:
        ``(r, constant)``: r (n_runs,) float64, NaN where the run's true F_g is constant (or it has fewer than
        two samples); ``constant`` (n_runs,) bool marks those runs. A run whose *prediction* is constant while
        F_g varies gets r = 0: the model says nothing about that run's trend.
    """
    pred = np.asarray(pred, dtype=np.float64)
    true = np.asarray(true, dtype=np.float64)
    n_runs = len(offsets) - 1
    r = np.full(n_runs, np.nan)
    constant = np.zeros(n_runs, dtype=bool)
    for k in range(n_runs):
        a, b = int(offsets[k]), int(offsets[k + 1])
        y = true[a:b]
        if b - a < 2 or np.all(y == y[0]):
            constant[k] = True
            continue
        x = pred[a:b]
        dx = x - x.mean()
        dy = y - y.mean()
        sxx = float(dx @ dx)
        syy = float(dy @ dy)
        r[k] = 0.0 if sxx == 0.0 else float(np.clip((dx @ dy) / math.sqrt(sxx * syy), -1.0, 1.0))
    return r, constant


def _summary(r: np.ndarray, constant: np.ndarray) -> dict[str, float | int]:
    used = r[~constant]
    return {
        "mean": float(used.mean()) if used.size else float("nan"),
        "std": float(used.std()) if used.size else float("nan"),
        "n_runs": int(used.size),
        "n_constant_excluded": int(constant.sum()),
    }


def check_case(
    model: MicroMacroModel, runs: RunSet, *, cross_case: bool = False, what: str = "dataset"
) -> None:
    """Refuse data of another case (unless ``cross_case``) and data with another number of states (always)."""
    if runs.case is not None and model.case is not None and runs.case != model.case and not cross_case:
        raise SwarmkitError(
            f"{what} {runs.path or runs.name}: holds case {runs.case!r} runs but the model is for case "
            f"{model.case!r} (use --cross-case / cross_case=True for a cross-case evaluation)"
        )
    model._check_width(runs)


def evaluate(model: MicroMacroModel, runs: RunSet | Iterable, *, cross_case: bool = False) -> pd.DataFrame:
    """Per-run correlations of a trained model on a dataset (see :meth:`MicroMacroModel.correlations`).

    Data of another case is refused unless ``cross_case`` (the B1 model on B2's validation sets and the
    reverse, as in Fig. 4).
    """
    rs = RunSet.of(runs)
    check_case(model, rs, cross_case=cross_case)
    return model.correlations(rs)


def sample_prediction(model: MicroMacroModel, runs: RunSet, run_id: int | None = None) -> pd.DataFrame:
    """Times, true and predicted F_g of one run (the paper's Fig. 5).

    With ``run_id`` None, the run shown is the one of median correlation among the runs with a varying F_g (a
    representative run, not the best one). Columns: run_id, time, F_true, F_pred, pearson.
    """
    df = model.correlations(runs)
    if run_id is None:
        used = df[~df.constant].sort_values(["pearson", "run_id"], kind="stable")
        if used.empty:
            used = df
        run_id = int(used.run_id.iloc[(len(used) - 1) // 2])
    match = [r for r in runs.runs if r.run_id == run_id]
    if not match:
        raise SwarmkitError(f"dataset {runs.path or runs.name}: has no run with run_id {run_id}")
    run = match[0]
    pearson = df.loc[df.run_id == run_id, "pearson"].iloc[0]
    return pd.DataFrame(
        {
            "run_id": run.run_id,
            "time": run.times,
            "F_true": run.F_g,
            "F_pred": model.predict_run(run),  # each sample from the run's history so far
            "pearson": pearson,
        }
    )


__all__ = ["check_case", "evaluate", "pearson_per_run", "sample_prediction"]
