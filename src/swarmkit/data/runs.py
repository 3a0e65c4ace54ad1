"""Model 1's view of a dataset: the runs of one training or validation set, as state fractions and fitness.

:class:`RunSet` is what :class:`swarmkit.model1.estimator.MicroMacroModel` trains and is scored on;
:func:`load_runs` builds one from a dataset folder (through :func:`swarmkit.data.samples.state_fractions`, the
one definition of P_s). The set keeps the identity of its data (a hash of the runs table), which a model's
sidecar records."""

from __future__ import annotations

import hashlib
import os
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from swarmkit.data.io import hash_table
from swarmkit.data.samples import RunSamples
from swarmkit.errors import SwarmkitError


def run_length(run: RunSamples) -> int:
    """Number of logged instants of a run."""
    return int(run.F_g.shape[0])


def is_constant(run: RunSamples) -> bool:
    """True when F_g never changes in the run: its Pearson correlation is then undefined."""
    return run_length(run) < 2 or bool(np.all(run.F_g == run.F_g[0]))


@dataclass(frozen=True, eq=False)
class RunSet:
    """The runs of one dataset (training set or validation set), in run order, with the dataset's identity.

    Attributes:
        name: short name used in learning curves and reports (``"train"``, ``"vs1"``, ``"VS 2 (B2)"``...).
        runs: the runs, in the dataset's run order (the order training streams them).
        case: the case study that produced the data (``None`` for synthetic data).
        path: the dataset folder, if it came from one.
        runs_hash: SHA-256 of the dataset's runs table, or of the arrays for data built in memory; identifies
            the training data in a model's sidecar.
    """

    name: str
    runs: tuple[RunSamples, ...]
    case: str | None = None
    path: str | None = None
    runs_hash: str = ""

    def __post_init__(self) -> None:
        runs = tuple(_as_run(r) for r in self.runs)
        object.__setattr__(self, "runs", runs)
        if runs:
            widths = {r.P_s.shape[1] for r in runs}
            if len(widths) != 1:
                raise SwarmkitError(
                    f"dataset {self.path or self.name}: runs disagree on the number of states "
                    f"({sorted(widths)})"
                )
        if not self.runs_hash:
            object.__setattr__(self, "runs_hash", _hash_runs(runs))

    @classmethod
    def of(
        cls, runs: RunSet | Iterable[RunSamples | tuple], name: str = "runs", case: str | None = None
    ) -> RunSet:
        """A RunSet from a RunSet (returned as is) or from runs / ``(run_id, times, P_s, F_g)`` tuples."""
        if isinstance(runs, RunSet):
            return runs
        return cls(name=name, runs=tuple(runs), case=case)

    @property
    def n_runs(self) -> int:
        return len(self.runs)

    @property
    def n_samples(self) -> int:
        return sum(run_length(r) for r in self.runs)

    @property
    def n_states(self) -> int:
        if not self.runs:
            raise SwarmkitError(f"dataset {self.path or self.name}: has no runs")
        return int(self.runs[0].P_s.shape[1])

    def identity(self) -> dict[str, Any]:
        """What a model's sidecar records about its training data."""
        return {
            "name": self.name,
            "path": self.path,
            "case": self.case,
            "n_runs": self.n_runs,
            "n_samples": self.n_samples,
            "runs_hash": self.runs_hash,
        }

    def stacked(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """All samples stacked: P_s (n, N) float32, F_g (n,) float64, and run start offsets (n_runs + 1,)."""
        lengths = np.array([run_length(r) for r in self.runs], dtype=np.int64)
        offsets = np.concatenate([[0], np.cumsum(lengths)])
        if not self.runs:
            return np.zeros((0, 0), np.float32), np.zeros(0), offsets
        x = np.concatenate([r.P_s for r in self.runs]).astype(np.float32)
        y = np.concatenate([r.F_g for r in self.runs])
        return x, y, offsets


def _as_run(r: RunSamples | tuple | Any) -> RunSamples:
    """A run as the data layer's :class:`~swarmkit.data.samples.RunSamples` (float64, shapes checked)."""
    if isinstance(r, tuple) and len(r) == 4:
        run_id, times, p_s, f_g = r
    elif all(hasattr(r, a) for a in ("run_id", "times", "P_s", "F_g")):
        run_id, times, p_s, f_g = r.run_id, r.times, r.P_s, r.F_g
    else:
        raise SwarmkitError(f"expected a run as (run_id, times, P_s, F_g), got {type(r).__name__}")
    times = np.asarray(times, dtype=np.float64).reshape(-1)
    p_s = np.asarray(p_s, dtype=np.float64)
    f_g = np.asarray(f_g, dtype=np.float64).reshape(-1)
    if p_s.ndim != 2 or p_s.shape[0] != f_g.shape[0] or times.shape[0] != f_g.shape[0]:
        raise SwarmkitError(
            f"run {run_id}: expected times (n,), P_s (n, n_states) and F_g (n,) of one length n, "
            f"got shapes {times.shape}, {p_s.shape}, {f_g.shape}"
        )
    return RunSamples(int(run_id), times, p_s, f_g)


def _hash_runs(runs: Sequence[RunSamples]) -> str:
    h = hashlib.sha256(b"swarmkit.model1.runs.v1")
    for r in runs:
        h.update(np.int64(r.run_id).tobytes())
        for a in (r.times, r.P_s, r.F_g):
            h.update(np.ascontiguousarray(a, dtype=np.float64).tobytes())
    return h.hexdigest()


def load_runs(folder: str | os.PathLike, *, name: str | None = None, case: str | None = None) -> RunSet:
    """Read a dataset folder and turn it into Model 1's view (state fractions and fitness per run).

    Args:
        folder: a dataset folder of :mod:`swarmkit.data` (``runs.parquet``, ``log.parquet``...).
        name: the set's name in learning curves; default: the runs table's ``dataset`` value, else the folder
            name.
        case: if given, the case study the data must come from (a clear error otherwise).

    Raises:
        SwarmkitError: unreadable dataset, a dataset of another case, or a dataset without usable samples.
    """
    from swarmkit.cases import get_case
    from swarmkit.data import read_dataset
    from swarmkit.data.samples import state_fractions

    folder = Path(folder)
    ds = read_dataset(folder)
    ds_case = str(ds.case)
    if case is not None and ds_case != case:
        raise SwarmkitError(f"dataset {folder}: holds case {ds_case!r} runs, expected case {case!r}")
    n_states = get_case(ds_case).n_states
    if len(ds.runs) == 0:
        raise SwarmkitError(f"dataset {folder}: has no runs; expected at least one run")
    runs = tuple(r for r in _iter_fractions(state_fractions(ds.log, n_states)) if len(r[3]) > 0)
    if not runs:
        raise SwarmkitError(
            f"dataset {folder}: no logged sample has a robot with a state; nothing to learn from"
        )
    if name is None:
        values = ds.runs["dataset"].unique() if "dataset" in ds.runs else []
        name = str(values[0]) if len(values) == 1 else folder.name
    return RunSet(name=name, runs=runs, case=ds_case, path=str(folder), runs_hash=hash_table(ds.runs))


def _iter_fractions(result: Any) -> Iterator[Any]:
    """Runs of ``state_fractions``'s answer: an iterable of per-run tuples/records, or a mapping by run id."""
    if isinstance(result, Mapping):
        for run_id in sorted(result):
            value = result[run_id]
            yield (run_id, *value) if isinstance(value, tuple) else value
    else:
        yield from result


def sample_pairs(runs: Any) -> list[tuple[np.ndarray, np.ndarray]]:
    """``(P_s, F_g)`` of every non-empty run of a RunSet, of runs, or of ``(P_s, F_g)`` pairs."""
    if isinstance(runs, RunSet):
        items: Iterable[Any] = runs.runs
    elif isinstance(runs, RunSamples):
        items = [runs]
    else:
        items = runs
    out = []
    for r in items:
        if isinstance(r, tuple) and len(r) == 2:
            p, f = r
        else:
            run = _as_run(r)
            p, f = run.P_s, run.F_g
        if len(f):
            out.append((np.asarray(p), np.asarray(f, dtype=np.float64)))
    return out


__all__ = ["RunSamples", "RunSet", "is_constant", "load_runs", "run_length", "sample_pairs"]
