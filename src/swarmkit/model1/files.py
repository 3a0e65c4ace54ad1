"""Model 1 on disk: a torch ``state_dict`` (tensors only, loaded ``weights_only``) and a JSON sidecar.

The sidecar holds everything needed to rebuild and to judge the model (architecture, hyper-parameters, target
scaling, identity of the training data, metrics, learning curve). No pickles. The estimator's ``save`` and
``load`` call these functions.
"""

from __future__ import annotations

import io
import json
import math
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd
import torch

from swarmkit.atomic import atomic_path
from swarmkit.errors import SwarmkitError, check_is_fitted
from swarmkit.model1.network import MLP

#: Format tag and version of the JSON sidecar; bump the version when its meaning changes.
if TYPE_CHECKING:  # the estimator imports this module; this one only reads and builds estimators
    from swarmkit.model1.estimator import MicroMacroModel

#: The learning curve's columns, in the estimator's ``learning_curve_`` and in the sidecar.
CURVE_COLUMNS = ("runs_seen", "set", "mean", "std", "n_runs", "n_constant_excluded")


def jsonable(v: object) -> object:
    """A numpy scalar as a plain Python one, and a non-finite float as None (JSON has no NaN)."""
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


SIDECAR_FORMAT = "swarmkit.model1"
SIDECAR_VERSION = 1


def sidecar_path(path: str | os.PathLike) -> Path:
    """The JSON sidecar of a weights file: ``model1.pt`` -> ``model1.json``."""
    return Path(path).with_suffix(".json")


def read_sidecar(path: str | os.PathLike) -> dict[str, Any]:
    """A model's sidecar, validated enough to rebuild the model (clear errors otherwise)."""
    side = sidecar_path(path)
    try:
        meta = json.loads(side.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise SwarmkitError(
            f"model sidecar {side}: file not found; expected it beside {Path(path).name}"
        ) from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise SwarmkitError(f"model sidecar {side}: not valid JSON ({exc})") from None
    if not isinstance(meta, dict) or meta.get("format") != SIDECAR_FORMAT:
        raise SwarmkitError(
            f"model sidecar {side}: key 'format' must be {SIDECAR_FORMAT!r}; not a Model 1 file"
        )
    if meta.get("version") != SIDECAR_VERSION:
        raise SwarmkitError(
            f"model sidecar {side}: version {meta.get('version')!r}, expected {SIDECAR_VERSION}"
        )
    for key in ("hyperparameters", "normalisation"):
        if not isinstance(meta.get(key), dict):
            raise SwarmkitError(f"model sidecar {side}: missing the {key!r} object")
    return meta


def sidecar(model: MicroMacroModel) -> dict[str, Any]:
    """The JSON sidecar's content (everything but the weights)."""
    check_is_fitted(model)
    curve = getattr(model, "learning_curve_", pd.DataFrame(columns=list(CURVE_COLUMNS)))
    return {
        "format": SIDECAR_FORMAT,
        "version": SIDECAR_VERSION,
        "case": model.case,
        "architecture": {
            "type": "mlp-relu" if model.architecture == "feedforward" else "mlp-relu-memory",
            "n_inputs": model.n_inputs,
            "hidden": model.hidden,
            "layers": model.layers,
            "tied_hidden": model.tied_hidden,
            "n_outputs": 1,
            **({"memory_timescales_s": list(model._timescales())} if model.architecture == "memory" else {}),
        },
        "hyperparameters": model.get_params(),
        "normalisation": {
            "input": "none (state fractions, rows sum to 1"
            + (
                "; and their moving averages: swarmkit.model1.memory)"
                if model.architecture == "memory"
                else ")"
            ),
            "target": model.target_scaling,
            "target_mean": model.target_mean_,
            "target_std": model.target_std_,
        },
        "training_data": getattr(model, "training_data_", None),
        "training": {
            "runs_seen": getattr(model, "runs_seen_", None),
            "adam_steps": getattr(model, "n_steps_", None),
            "torch": torch.__version__,
        },
        "metrics": getattr(model, "metrics_", {}),
        "snapshots": sorted(getattr(model, "snapshots_", {}) or {}),
        "learning_curve": [{k: jsonable(v) for k, v in row.items()} for row in curve.to_dict("records")],
    }


def save(model: MicroMacroModel, path: str | os.PathLike) -> tuple[Path, Path]:
    """Write the weights (``path``, a torch state_dict) and the sidecar (``path`` with suffix ``.json``).

    Both files are written to temporary files first and then renamed, so a failure leaves any previous
    model untouched. Returns the two paths.
    """
    check_is_fitted(model)
    path = Path(path)
    side = sidecar_path(path)
    tensors = {f"net.{k}": v.detach().clone() for k, v in model.net_.state_dict().items()}
    for runs_seen, sd in (getattr(model, "snapshots_", {}) or {}).items():
        tensors.update({f"snapshot.{runs_seen}.{k}": v for k, v in sd.items()})
    text = json.dumps(sidecar(model), indent=2, allow_nan=True)
    with atomic_path(path) as tmp_pt, atomic_path(side) as tmp_js:
        buf = io.BytesIO()  # a file object: the zip's inner folder is then "archive", not the temp name
        torch.save(tensors, buf)
        tmp_pt.write_bytes(buf.getvalue())
        tmp_js.write_text(text + "\n", encoding="utf-8")
    return path, side


def load(
    cls: type[MicroMacroModel], path: str | os.PathLike, *, case: str | None = None, cross_case: bool = False
) -> MicroMacroModel:
    """Load a saved model; with ``case`` given, refuse a model of another case unless ``cross_case``."""
    path = Path(path)
    side = sidecar_path(path)
    meta = read_sidecar(path)
    if case is not None and meta.get("case") != case and not cross_case:
        raise SwarmkitError(
            f"model {side}: was trained for case {meta.get('case')!r}, expected case {case!r} "
            "(pass cross_case=True / --cross-case to evaluate it on another case's data)"
        )
    hp = dict(meta["hyperparameters"])
    try:
        model = cls(**hp)
    except TypeError as exc:
        raise SwarmkitError(
            f"model {side}: hyperparameters do not match this swarmkit version ({exc})"
        ) from None
    try:
        tensors = torch.load(path, map_location="cpu", weights_only=True)
    except FileNotFoundError:
        raise SwarmkitError(
            f"model {path}: file not found; expected the weights beside {side.name}"
        ) from None
    except Exception as exc:  # torch raises many types for a corrupt or non-tensor file
        raise SwarmkitError(
            f"model {path}: not a readable tensor state_dict ({type(exc).__name__})"
        ) from None
    if not isinstance(tensors, dict):
        raise SwarmkitError(f"model {path}: expected a dict of tensors, got {type(tensors).__name__}")
    net = MLP(model.n_inputs, model.hidden, model.layers, model.tied_hidden)
    snaps: dict[int, dict[str, torch.Tensor]] = {}
    main: dict[str, torch.Tensor] = {}
    for key, value in tensors.items():
        if key.startswith("net."):
            main[key[4:]] = value
        elif key.startswith("snapshot."):
            _, runs_seen, name = key.split(".", 2)
            snaps.setdefault(int(runs_seen), {})[name] = value
    try:
        net.load_state_dict(main)
        for sd in snaps.values():
            MLP(model.n_inputs, model.hidden, model.layers, model.tied_hidden).load_state_dict(sd)
    except RuntimeError as exc:
        first = str(exc).splitlines()[0]
        raise SwarmkitError(
            f"model {path}: weights do not fit the architecture in {side.name} ({first})"
        ) from None
    norm = meta["normalisation"]
    model.net_ = net
    model.target_mean_ = float(norm["target_mean"])
    model.target_std_ = float(norm["target_std"])
    model.snapshots_ = snaps
    model.training_data_ = meta.get("training_data")
    model.metrics_ = meta.get("metrics", {})
    model.runs_seen_ = meta.get("training", {}).get("runs_seen")
    model.n_steps_ = meta.get("training", {}).get("adam_steps")
    model.learning_curve_ = pd.DataFrame(meta.get("learning_curve", []), columns=list(CURVE_COLUMNS))
    return model


__all__ = ["SIDECAR_FORMAT", "SIDECAR_VERSION", "load", "read_sidecar", "save", "sidecar", "sidecar_path"]
