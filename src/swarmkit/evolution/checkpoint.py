"""Checkpoints (no pickle): one zip file, written atomically after every generation.

It holds ``state.json`` (settings, generation, logbook, the private Python ``random`` state, the numpy
generator's state, the run counter) and ``.npy`` members (population genes and fitnesses; for the hybrid the
cumulative transition counts and Model 1's weights, Adam moments and batch-order generator). Resuming from
it gives the same logbook as an uninterrupted run with the same seed.
"""

from __future__ import annotations

import io
import json
import os
import zipfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from swarmkit.atomic import atomic_path
from swarmkit.cases.base import CaseStudy
from swarmkit.errors import SwarmkitError
from swarmkit.evolution.settings import EvolutionSettings
from swarmkit.evolution.state import EvolutionState, new_state
from swarmkit.sim.lanes import engine_name

CHECKPOINT_FORMAT = "swarmkit.evolution-checkpoint"
CHECKPOINT_VERSION = 1


def _random_state_to_json(state: tuple) -> list:
    version, internal, gauss = state
    return [version, list(internal), gauss]


def _random_state_from_json(data: Sequence) -> tuple:
    version, internal, gauss = data
    return (int(version), tuple(int(x) for x in internal), gauss)


def save_checkpoint(path: str | os.PathLike[str], state: EvolutionState) -> Path:
    """Write the evolution's state atomically as one zip: ``state.json`` + ``.npy`` arrays."""
    meta: dict[str, Any] = {
        "format": CHECKPOINT_FORMAT,
        "version": CHECKPOINT_VERSION,
        "case": state.case,
        "case_params": state.case_params,
        "settings": state.settings.to_json(),
        "generation": state.generation,
        "run_counter": state.run_counter,
        "logbook": state.logbook,
        "python_random_state": _random_state_to_json(state.ga_random.getstate()),
        "numpy_state": state.models_rng.bit_generator.state,
        "model_based_index": state.model_based_index,
        "model_based_info": state.model_based_info,
        "numba_engine": engine_name(),
    }
    arrays = {"genes": state.genes, "fitness": state.fitness}
    if state.model_based_policy is not None:
        arrays["model_based_policy"] = state.model_based_policy
    if state.models is not None:
        hmeta, harrays = state.models.state()
        meta["hybrid"] = hmeta
        arrays.update(harrays)
    meta["arrays"] = sorted(arrays)
    target = Path(path)
    with atomic_path(target) as tmp:
        with zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_DEFLATED) as zf:
            zf.writestr("state.json", json.dumps(meta, indent=1))
            for name, arr in arrays.items():
                buf = io.BytesIO()
                np.save(buf, np.ascontiguousarray(arr), allow_pickle=False)
                zf.writestr(f"{name}.npy", buf.getvalue())
    return target


def read_checkpoint(path: str | os.PathLike[str]) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """The JSON state and the arrays of a checkpoint; a SwarmkitError naming the file if it is not one."""
    p = Path(path)
    if not p.is_file():
        raise SwarmkitError(f"checkpoint {p} does not exist; run without --resume to start a new evolution")
    try:
        with zipfile.ZipFile(p) as zf:
            meta = json.loads(zf.read("state.json"))
            if not isinstance(meta, dict) or meta.get("format") != CHECKPOINT_FORMAT:
                raise SwarmkitError(f"checkpoint {p}: key 'format' is not {CHECKPOINT_FORMAT!r}")
            if meta.get("version") != CHECKPOINT_VERSION:
                raise SwarmkitError(
                    f"checkpoint {p}: version {meta.get('version')!r}; expected {CHECKPOINT_VERSION}"
                )
            arrays = {}
            for name in meta.get("arrays", []):
                with zf.open(f"{name}.npy") as fh:
                    arrays[name] = np.load(io.BytesIO(fh.read()), allow_pickle=False)
    except (zipfile.BadZipFile, KeyError, ValueError, OSError) as exc:
        raise SwarmkitError(f"checkpoint {p} is not a readable evolution checkpoint ({exc})") from None
    return meta, arrays


def check_resumable(
    path: Path, meta: Mapping[str, Any], case: CaseStudy, settings: EvolutionSettings
) -> None:
    """A SwarmkitError naming the first setting (or the case) in which the checkpoint differs."""
    if meta.get("case") != case.name:
        raise SwarmkitError(f"checkpoint {path} is for case {meta.get('case')!r}, not case {case.name!r}")
    saved_engine = meta.get("numba_engine", "scalar")  # checkpoints from before the choice: scalar
    engine = engine_name()
    if saved_engine != engine:
        raise SwarmkitError(
            f"checkpoint {path} was written by the {saved_engine} engine, and this run uses the {engine} "
            f"engine ($SWARMKIT_ENGINE): its generations would not continue the same runs; resume with "
            f"SWARMKIT_ENGINE={saved_engine}, or start a new evolution"
        )
    saved = EvolutionSettings.from_json(meta["settings"]).to_json()
    wanted = settings.to_json()
    for key in wanted:
        if key != "generations" and saved.get(key) != wanted[key]:
            raise SwarmkitError(
                f"checkpoint {path}: setting {key} is {saved.get(key)!r}, but {wanted[key]!r} was asked for; "
                "resume with the same settings or start a new checkpoint"
            )
    if meta.get("case_params") != {k: float(v) for k, v in case.params.items()}:
        raise SwarmkitError(
            f"checkpoint {path}: the case's controller parameters differ from the checkpoint's"
        )


def restore_state(
    path: Path,
    meta: Mapping[str, Any],
    arrays: Mapping[str, np.ndarray],
    case: CaseStudy,
    settings: EvolutionSettings,
) -> EvolutionState:
    """The state a checkpoint holds (its settings checked by :func:`check_resumable` first)."""
    state = new_state(case, settings)  # fresh objects of the right shapes, then overwritten
    state.generation = int(meta["generation"])
    state.run_counter = int(meta["run_counter"])
    state.logbook = [dict(r) for r in meta["logbook"]]
    state.ga_random.setstate(_random_state_from_json(meta["python_random_state"]))
    state.models_rng.bit_generator.state = meta["numpy_state"]
    state.model_based_index = int(meta.get("model_based_index", -1))
    state.model_based_info = dict(meta.get("model_based_info", {}))
    genes = np.asarray(arrays["genes"], dtype=np.float64)
    if genes.shape != state.genes.shape:
        raise SwarmkitError(
            f"checkpoint {path}: population genes have shape {genes.shape}, expected {state.genes.shape}"
        )
    state.genes = genes.copy()
    state.fitness = np.asarray(arrays["fitness"], dtype=np.float64).copy()
    if "model_based_policy" in arrays:
        state.model_based_policy = np.asarray(arrays["model_based_policy"], dtype=np.float64).copy()
    if state.models is not None:
        state.models.load_state(meta["hybrid"], arrays)
    return state


__all__ = [
    "CHECKPOINT_FORMAT",
    "CHECKPOINT_VERSION",
    "check_resumable",
    "read_checkpoint",
    "restore_state",
    "save_checkpoint",
]
