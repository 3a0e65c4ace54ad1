"""Steps ``train-model1`` and ``evaluate-model1``: Model 1's files (paper Figs. 4 and 5).

The core is :class:`swarmkit.model1.estimator.MicroMacroModel` (arrays and runs in, a fitted estimator out);
this module is the only code that reads the datasets and writes the weights, the sidecar and the CSV tables.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable
from dataclasses import dataclass, fields
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from swarmkit import seeding
from swarmkit.cli_steps import Arg, Call, CostCall, StepCommand, Work, arg
from swarmkit.errors import SwarmkitError
from swarmkit.settings import same_as, setting

if TYPE_CHECKING:  # torch and pandas load when a function runs, not for --help (swarmkit.commands)
    import pandas as pd

    from swarmkit.data.runs import RunSet
    from swarmkit.model1.estimator import MicroMacroModel


@dataclass(frozen=True)
class Settings:
    """The settings of ``train-model1`` (hidden, lr and architecture: None is the case's, paper Table 1: the
    case module holds those, ``CaseStudy.model1_hidden``, ``model1_lr`` and ``model1_architecture``)."""

    epochs: int = setting(
        10,
        "passes over each training run before the next (streaming; docs/fidelity.md M2)",
        config="model1.epochs",
        minimum=1,
    )
    batch_size: int = setting(32, "samples per Adam step", config="model1.batch_size", minimum=1)
    record_every: int = setting(
        10, "learning-curve point every this many training runs", config="model1.record_every", minimum=1
    )
    threads: int = setting(
        1, "torch CPU threads (more is slower for this small network)", config="model1.threads", minimum=1
    )
    hidden: int | None = setting(
        None, "hidden layer width (None: the case's, paper Table 1)", config="model1.hidden", minimum=1
    )
    lr: float | None = setting(
        None,
        "Adam learning rate (None: the case's, paper Table 1)",
        config="model1.lr",
        exclusive_minimum=0,
    )
    architecture: str | None = setting(
        None,
        "feedforward: P_s(t) in (the paper's); memory: P_s(t) and its moving averages over 15, 60 and 240 s "
        "(None: the case's; docs/optimisation.md, 'Model 1 with memory')",
        config="model1.architecture",
        choices=("feedforward", "memory"),
    )
    layers: int = setting(3, "hidden H x H layers", config="model1.layers", minimum=0)
    target_scaling: str = setting(
        "standardize", "target scaling", config="model1.target_scaling", choices=("standardize", "none")
    )
    tied_hidden: bool = setting(
        False, "share the hidden layers' weights (the original's network)", config="model1.tied_hidden"
    )
    seed: int = setting(
        0,
        "root seed; the network's own seed is seeding.step_seed(root seed, case, 'model1')",
        config="root_seed",
        minimum=0,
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
            "architecture": self.architecture,
            "target_scaling": self.target_scaling,
            "tied_hidden": self.tied_hidden,
            "seed": model1_seed(self.seed, case),
            "threads": self.threads,
        }


def model1_seed(root_seed: int, case: str, member: int = 0) -> int:
    """Model 1's seed (weights, batch order): 63 bits of ``step_seed(root_seed, case, "model1")``.

    ``member`` k >= 1 is the k-th extra network of the S_des confidence rule (``train-model1-members``):
    63 bits of ``step_seed(root_seed, case, "model1", k)``, so member 0 is the workflow's Model 1 itself and
    every member is an independent draw of the one root seed."""
    if not isinstance(member, int) or member < 0:
        raise SwarmkitError(f"ensemble member {member!r}: expected an integer >= 0")
    seq = seeding.step_seed(root_seed, case, "model1", *((member,) if member else ()))
    return int(seq.generate_state(1, dtype=np.uint64)[0] >> 1)


@dataclass(frozen=True)
class Inputs:
    """Training dataset folder, validation dataset folders and (optionally) their names in the curve."""

    train: Path = arg("training dataset folder", flag="--train", metavar="DIR", type=Path)
    validate: tuple[Path, ...] = arg(
        "validation dataset folders (VS1 VS2 VS3)",
        flag="--validate",
        nargs="+",
        metavar="DIR",
        type=Path,
        default=(),
    )
    names: tuple[str, ...] | None = arg(
        "names of the validation sets in the curve", flag="--names", nargs="+", metavar="NAME", default=None
    )


@dataclass(frozen=True)
class Outputs:
    """The weights file (its sidecar ``.json`` is written beside it) and the learning curve's CSV."""

    model: Path = arg("weights file (model1.pt); sidecar beside", flag="--out", metavar="FILE", type=Path)
    curve: Path | None = arg(  # None: learning_curve.csv beside the model
        "learning curve (default: learning_curve.csv beside --out)",
        flag="--curve-out",
        metavar="CSV",
        type=Path,
        default=None,
    )


def curve_path(model_path: str | Path) -> Path:
    """Default place of a model's learning curve: ``learning_curve.csv`` in the model file's folder."""
    return Path(model_path).parent / "learning_curve.csv"


def run(
    settings: Settings,
    inputs: Inputs,
    outputs: Outputs,
    *,
    on_progress: Callable[[int, int], None] | None = None,
) -> MicroMacroModel:
    """Read the data, train, write the weights, the sidecar and the curve CSV.

    All inputs are read and checked before anything is written. ``on_progress``: (training runs done,
    training runs), :meth:`swarmkit.model1.estimator.MicroMacroModel.fit`.
    """
    from swarmkit.atomic import atomic_path
    from swarmkit.data.runs import load_runs
    from swarmkit.model1.estimator import MicroMacroModel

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
    model.fit(train, vsets, record_every=settings.record_every, on_progress=on_progress)
    curve_out = curve_path(outputs.model) if outputs.curve is None else outputs.curve
    with atomic_path(curve_out) as tmp:
        model.learning_curve_.to_csv(tmp, index=False)
        model.save(outputs.model)
    return model


@dataclass(frozen=True)
class MembersSettings:
    """The settings of ``train-model1-members``: how many networks the S_des confidence rule uses; the
    recipe is Model 1's (``Settings``: its fields, declared there once, :func:`swarmkit.settings.same_as`),
    so the members differ from Model 1 in their seed only."""

    members: int = setting(
        5,
        "Model 1 networks of S_des (its ensemble), Model 1 included (1: Model 1 alone; the default by the "
        "measurement of docs/optimisation.md section 4c)",
        config="desired.members",
        minimum=1,
    )
    epochs: int = same_as(Settings, "epochs")
    batch_size: int = same_as(Settings, "batch_size")
    threads: int = same_as(Settings, "threads")
    hidden: int | None = same_as(Settings, "hidden")
    lr: float | None = same_as(Settings, "lr")
    architecture: str | None = same_as(Settings, "architecture")
    layers: int = same_as(Settings, "layers")
    target_scaling: str = same_as(Settings, "target_scaling")
    tied_hidden: bool = same_as(Settings, "tied_hidden")
    seed: int = setting(
        0,
        "root seed; member k's seed is seeding.step_seed(root seed, case, 'model1', k)",
        config="root_seed",
        minimum=0,
    )
    case: str | None = setting(None, "refuse training data that is not of this case")

    def recipe(self) -> Settings:
        """Model 1's settings that the members share (every field of both classes but the member count)."""
        shared = {f.name for f in fields(Settings)} & {f.name for f in fields(self)}
        return Settings(**{name: getattr(self, name) for name in sorted(shared)})


@dataclass(frozen=True)
class MembersInputs:
    """The training dataset folder and (optionally) VS1, for each member's correlation in its sidecar."""

    train: Path = arg("training dataset folder", flag="--train", metavar="DIR", type=Path)
    validate: Path | None = arg(
        "VS1 dataset folder (each member's correlation)",
        flag="--validate",
        metavar="DIR",
        type=Path,
        default=None,
    )


def member_path(folder: str | Path, k: int) -> Path:
    """Where member ``k`` (1-based: member 0 is Model 1 itself, ``train-model1``) is written."""
    return Path(folder) / f"member{k}.pt"


def train_members(
    settings: MembersSettings,
    inputs: MembersInputs,
    out_dir: Path,
    *,
    on_progress: Callable[[int, int], None] | None = None,
) -> list[MicroMacroModel]:
    """Train members 1..K-1 of the confidence rule on the training set, together
    (:func:`swarmkit.model1.ensemble.fit_ensemble`), and write ``member<k>.pt`` (+ sidecar) into
    ``out_dir``. Everything is read and trained before anything is written. ``on_progress``: (training
    runs done, training runs)."""
    from swarmkit.data.runs import load_runs
    from swarmkit.model1.ensemble import fit_ensemble
    from swarmkit.model1.estimator import MicroMacroModel

    if not isinstance(settings.members, int) or settings.members < 2:
        raise SwarmkitError(
            f"--members {settings.members!r}: expected an integer >= 2 (member 0 is Model 1 itself; with one "
            "network there is nothing to train here)"
        )
    train = load_runs(inputs.train, name="train", case=settings.case)
    case = str(train.case)
    vsets: dict[str, RunSet] = {}
    if inputs.validate is not None:
        vs = load_runs(inputs.validate, name="VS1")
        if vs.case != train.case:
            raise SwarmkitError(
                f"dataset {inputs.validate}: holds case {vs.case!r} runs but the training data "
                f"{inputs.train} is case {train.case!r}"
            )
        vsets["VS1"] = vs
    recipe = settings.recipe()
    models = []
    for k in range(1, settings.members):
        params = {**recipe.hyperparameters(case), "seed": model1_seed(settings.seed, case, k)}
        models.append(MicroMacroModel.for_case(case, **params, keep_snapshots=False))
    fit_ensemble(models, train, vsets, on_progress=on_progress)
    for k, m in enumerate(models, start=1):
        m.save(member_path(out_dir, k))
    return models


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
    model: Path = arg("weights file (model1.pt)", flag="--model", metavar="FILE", type=Path)
    data: Path = arg("dataset folder to evaluate on", flag="--data", metavar="DIR", type=Path)


@dataclass(frozen=True)
class EvaluateOutputs:
    """Per-run correlations (or the curve) CSV and one run's true and predicted F_g CSV (at least one)."""

    scores: Path | None = arg(
        "per-run correlations, or the curve with --curve",
        flag="--out",
        metavar="CSV",
        type=Path,
        default=None,
    )
    prediction: Path | None = arg(
        "one run's true and predicted F_g (Fig. 5)",
        flag="--prediction-out",
        aliases=("--sample-out",),
        metavar="CSV",
        type=Path,
        default=None,
    )


def evaluate(settings: EvaluateSettings, inputs: EvaluateInputs, outputs: EvaluateOutputs) -> pd.DataFrame:
    """A saved model on one dataset: per-run correlations, or with ``curve`` the learning curve on this
    dataset from the model's training snapshots (Fig. 4's cross-case lines); and one run's prediction (Fig. 5,
    the run of median correlation unless ``prediction_run``). Returns the scores or the curve."""
    from swarmkit.atomic import atomic_path
    from swarmkit.data.runs import load_runs
    from swarmkit.model1.estimator import MicroMacroModel, check_case, sample_prediction
    from swarmkit.model1.files import read_sidecar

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


def _report_training(model: MicroMacroModel, c: Call) -> list[str]:
    lines = []
    for name, m in model.metrics_.items():
        mean = "none" if m["mean"] is None else f"{m['mean']:.3f}"  # None: every run's F_g was constant
        lines.append(
            f"{name}: mean correlation {mean} over {m['n_runs']} runs "
            f"({m['n_constant_excluded']} constant-F_g runs left out)"
        )
    return lines


def _report_members(models: list[MicroMacroModel], c: Call) -> list[str]:
    lines = []
    for k, m in enumerate(models, start=1):
        vs1 = m.metrics_.get("VS1")
        extra = f", VS1 mean correlation {vs1['mean']:.3f}" if vs1 else ""
        lines.append(f"member {k}: seed {m.seed}{extra}")
    return [*lines, f"{len(models)} members trained together in {models[0].fit_seconds_:.1f} s"]


def _report_evaluation(table: pd.DataFrame, c: Call) -> str:
    if c.settings.curve:
        last = table.iloc[-1]
        return f"{last['set']}: mean correlation {last['mean']:.3f} after {last['runs_seen']} training runs"
    used = table[~table.constant]
    return (
        f"mean correlation {used.pearson.mean():.3f} over {len(used)} runs "
        f"({int(table.constant.sum())} constant-F_g runs left out)"
    )


def _cost(c: CostCall) -> Work | None:
    """Sample-epochs: the training runs' samples x the epochs; a learning-curve point every
    ``record_every`` training runs, each over the validation runs' samples."""
    train = c.data(str(c.args.train))
    vsets = [c.data(str(v)) for v in c.args.validate or ()]
    if train is None or any(v is None for v in vsets):
        return None
    points = train.runs / c.settings.record_every
    return Work(
        {
            "sample-epoch": train.runs * train.instants * c.settings.epochs,
            "curve sample": points * sum(v.runs * v.instants for v in vsets),
        }
    )


def _members_cost(c: CostCall) -> Work | None:
    """The K - 1 networks' sample-epochs, trained together (a shared part, and one per network)."""
    train = c.data(str(c.args.train))
    if train is None:
        return None
    sample_epochs = train.runs * train.instants * c.settings.epochs
    extra = max(c.settings.members - 1, 0)
    return Work(
        {
            "ensemble sample-epoch": sample_epochs if extra else 0.0,
            "member sample-epoch": extra * sample_epochs,
        }
    )


#: ``swarmkit train-model1`` (swarmkit.cli_steps).
CLI = StepCommand(
    run,
    Settings,
    Inputs,
    Outputs,
    report=_report_training,
    progress=("training run", lambda c: f"train-model1 {c.args.train}"),
    cost=_cost,
)
#: ``swarmkit train-model1-members``.
MEMBERS = StepCommand(
    train_members,
    MembersSettings,
    MembersInputs,
    extra=(
        Arg(
            ("--out-dir",),
            "folder for member1.pt .. member<K-1>.pt (+ sidecars)",
            required=True,
            metavar="DIR",
            type=Path,
        ),
    ),
    call=lambda step, c: step(c.settings, c.inputs, c.extra["out_dir"], **c.kwargs),
    report=_report_members,
    progress=("training run", lambda c: f"train-model1-members {c.args.train}"),
    cost=_members_cost,
)
#: ``swarmkit evaluate-model1``.
EVALUATE = StepCommand(
    evaluate,
    EvaluateSettings,
    EvaluateInputs,
    EvaluateOutputs,
    skip=("prediction_run",),
    extra=(  # by hand for its old alias --sample-run
        Arg(
            ("--prediction-run", "--sample-run"),
            "the run shown in --prediction-out (default: the run of median correlation)",
            dest="prediction_run",
            type=int,
            metavar="RUN_ID",
        ),
    ),
    report=_report_evaluation,
)


__all__ = [
    "EvaluateInputs",
    "EvaluateOutputs",
    "EvaluateSettings",
    "Inputs",
    "Outputs",
    "MembersInputs",
    "MembersSettings",
    "Settings",
    "curve_path",
    "member_path",
    "model1_seed",
    "train_members",
    "evaluate",
    "run",
]
