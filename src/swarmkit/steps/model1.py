"""Steps ``train-model1`` and ``evaluate-model1``: Model 1's files (paper Figs. 4 and 5).

The core is :class:`swarmkit.model1.MicroMacroModel` (arrays and runs in, a fitted estimator out); this module
is the only code that reads the datasets and writes the weights, the sidecar and the CSV tables.
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from swarmkit import seeding
from swarmkit.data.io import atomic_path
from swarmkit.data.runs import RunSet, load_runs
from swarmkit.errors import SwarmkitError
from swarmkit.model1 import MicroMacroModel, check_case, sample_prediction
from swarmkit.model1_files import read_sidecar
from swarmkit.steps.base import setting


@dataclass(frozen=True)
class Settings:
    """The settings of ``train-model1`` (hidden and lr: None is the case's, paper Table 1)."""

    epochs: int = setting(10, "passes over each training run before the next", config="model1.epochs")
    batch_size: int = setting(32, "samples per Adam step", config="model1.batch_size")
    record_every: int = setting(
        10, "learning-curve point every this many training runs", config="model1.record_every"
    )
    threads: int = setting(
        1, "torch CPU threads (more is slower for this small network)", config="model1.threads"
    )
    hidden: int | None = setting(None, "hidden layer width")
    lr: float | None = setting(None, "Adam learning rate")
    layers: int = setting(3, "hidden H x H layers")
    target_scaling: str = setting("standardize", "target scaling", choices=("standardize", "none"))
    tied_hidden: bool = setting(False, "share the hidden layers' weights (the original's network)")
    seed: int = setting(
        0, "root seed; the network's own seed is seeding.step_seed(root seed, case, 'model1')"
    )
    case: str | None = setting(None, "refuse training data that is not of this case")
    cross_case: bool = setting(False, "allow validation sets of another case")

    def hyperparameters(self, case: str) -> dict[str, object]:
        """The estimator's keyword arguments for ``case`` (None: keep the case's value). The network's
        seed comes from the seeding contract, so that every case's network and batch order are independent
        draws of the one root seed."""
        return {
            "epochs": self.epochs,
            "batch_size": self.batch_size,
            "hidden": self.hidden,
            "layers": self.layers,
            "lr": self.lr,
            "target_scaling": self.target_scaling,
            "tied_hidden": self.tied_hidden,
            "seed": model1_seed(self.seed, case),
            "threads": self.threads,
        }


def model1_seed(root_seed: int, case: str) -> int:
    """Model 1's seed (weights, batch order): 63 bits of ``step_seed(root_seed, case, "model1")``."""
    return int(seeding.step_seed(root_seed, case, "model1").generate_state(1, dtype=np.uint64)[0] >> 1)


@dataclass(frozen=True)
class Inputs:
    """Training dataset folder, validation dataset folders and (optionally) their names in the curve."""

    train: Path
    validate: tuple[Path, ...] = ()
    names: tuple[str, ...] | None = None


@dataclass(frozen=True)
class Outputs:
    """The weights file (its sidecar ``.json`` is written beside it) and the learning curve's CSV."""

    model: Path
    curve: Path | None = None  # None: learning_curve.csv beside the model


def curve_path(model_path: str | Path) -> Path:
    """Default place of a model's learning curve: ``learning_curve.csv`` in the model file's folder."""
    return Path(model_path).parent / "learning_curve.csv"


def run(settings: Settings, inputs: Inputs, outputs: Outputs) -> MicroMacroModel:
    """Read the data, train, write the weights, the sidecar and the curve CSV.

    All inputs are read and checked before anything is written.
    """
    train = load_runs(inputs.train, name="train", case=settings.case)
    names = inputs.names
    if names is not None and len(names) != len(inputs.validate):
        raise SwarmkitError(
            f"--names has {len(names)} name(s) for {len(inputs.validate)} validation folder(s); "
            "expected one each"
        )
    vsets: dict[str, RunSet] = {}
    for i, folder in enumerate(inputs.validate):
        vs = load_runs(folder, name=None if names is None else names[i])
        if vs.case != train.case and not settings.cross_case:
            raise SwarmkitError(
                f"dataset {folder}: holds case {vs.case!r} runs but the training data {inputs.train} is case "
                f"{train.case!r} (pass --cross-case to validate on another case)"
            )
        if vs.name in vsets:
            raise SwarmkitError(
                f"dataset {folder}: validation set name {vs.name!r} is used twice; pass --names"
            )
        vsets[vs.name] = vs
    model = MicroMacroModel.for_case(str(train.case), **settings.hyperparameters(str(train.case)))
    model.fit(train, vsets, record_every=settings.record_every)
    curve_out = curve_path(outputs.model) if outputs.curve is None else outputs.curve
    with atomic_path(curve_out) as tmp:
        model.learning_curve_.to_csv(tmp, index=False)
        model.save(outputs.model)
    return model


@dataclass(frozen=True)
class EvaluateSettings:
    """The settings of ``evaluate-model1``."""

    cross_case: bool = setting(False, "allow a dataset of another case")
    curve: bool = setting(False, "learning curve over the training snapshots instead of final scores")
    name: str | None = setting(None, "name of the set in the output (default: the dataset's)")
    prediction_run: int | None = setting(
        None, "run shown in --prediction-out (default: median r)", metavar="RUN_ID"
    )


@dataclass(frozen=True)
class EvaluateInputs:
    model: Path
    data: Path


@dataclass(frozen=True)
class EvaluateOutputs:
    """Per-run correlations (or the curve) CSV and one run's true and predicted F_g CSV (at least one)."""

    scores: Path | None = None
    prediction: Path | None = None


def evaluate(settings: EvaluateSettings, inputs: EvaluateInputs, outputs: EvaluateOutputs) -> pd.DataFrame:
    """A saved model on one dataset: per-run correlations, or with ``curve`` the learning curve on this
    dataset from the model's training snapshots (Fig. 4's cross-case lines); and one run's prediction (Fig. 5,
    the run of median correlation unless ``prediction_run``). Returns the scores or the curve."""
    if outputs.scores is None and outputs.prediction is None:
        raise SwarmkitError("evaluate-model1: nothing to write; give --out and/or --prediction-out")
    meta = read_sidecar(inputs.model)
    runs = load_runs(inputs.data, name=settings.name)
    model = MicroMacroModel.load(inputs.model, case=runs.case, cross_case=settings.cross_case)
    check_case(model, runs, cross_case=settings.cross_case)
    table = model.curve_on(runs, settings.name) if settings.curve else model.correlations(runs)
    if not settings.curve:
        table.insert(0, "set", runs.name)
        table.insert(0, "model_case", meta.get("case"))
    sample = None
    if outputs.prediction is not None:
        sample = sample_prediction(model, runs, settings.prediction_run)
    with contextlib.ExitStack() as stack:
        if outputs.scores is not None:
            table.to_csv(stack.enter_context(atomic_path(outputs.scores)), index=False)
        if sample is not None:
            sample.to_csv(stack.enter_context(atomic_path(outputs.prediction)), index=False)
    return table


__all__ = [
    "EvaluateInputs",
    "EvaluateOutputs",
    "EvaluateSettings",
    "Inputs",
    "Outputs",
    "Settings",
    "curve_path",
    "evaluate",
    "run",
]
