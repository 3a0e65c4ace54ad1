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
import torch

from swarmkit.atomic import atomic_path
from swarmkit.errors import SwarmkitError, check_is_fitted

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


def sidecar(model: MicroMacroModel, learned: dict[str, Any] | None = None) -> dict[str, Any]:
    """The JSON sidecar's content (everything but the weights): the hyper-parameters and the learned state
    but the tensors (``learned``: ``model.state_dict()["learned"]``, taken from the model when None)."""
    check_is_fitted(model)
    learned = model.state_dict()["learned"] if learned is None else learned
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
            "target_mean": learned["target_mean_"],
            "target_std": learned["target_std_"],
        },
        "training_data": learned["training_data_"],
        "training": {
            "runs_seen": learned["runs_seen_"],
            "adam_steps": learned["n_steps_"],
            "torch": torch.__version__,
        },
        "metrics": learned["metrics_"] if learned["metrics_"] is not None else {},
        "snapshots": sorted(getattr(model, "snapshots_", {}) or {}),
        "learning_curve": [{k: jsonable(v) for k, v in row.items()} for row in learned["learning_curve_"]],
    }


def save(model: MicroMacroModel, path: str | os.PathLike) -> tuple[Path, Path]:
    """Write the weights (``path``, a torch state_dict) and the sidecar (``path`` with suffix ``.json``).

    Both files are written to temporary files first and then renamed, so a failure leaves any previous
    model untouched. Returns the two paths.
    """
    state = model.state_dict()  # not fitted: NotFittedError
    path = Path(path)
    side = sidecar_path(path)
    tensors = state["tensors"]
    text = json.dumps(sidecar(model, state["learned"]), indent=2, allow_nan=True)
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
    norm, training = meta["normalisation"], meta.get("training", {})
    learned = {
        "target_mean_": norm.get("target_mean"),
        "target_std_": norm.get("target_std"),
        "training_data_": meta.get("training_data"),
        "metrics_": meta.get("metrics", {}),
        "runs_seen_": training.get("runs_seen"),
        "n_steps_": training.get("adam_steps"),
        "learning_curve_": meta.get("learning_curve", []),
    }
    try:
        return model.load_state_dict({"tensors": tensors, "learned": learned})
    except SwarmkitError as exc:
        raise SwarmkitError(f"model {path} ({side.name}): {exc}") from None


__all__ = ["SIDECAR_FORMAT", "SIDECAR_VERSION", "load", "read_sidecar", "save", "sidecar", "sidecar_path"]
