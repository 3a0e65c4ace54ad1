"""Model 1: the micro-macro network F_nn(P_s(t)) -> F_g(t) (paper §"Model 1: Micro-macro ... model").

A small ReLU MLP, trained with Adam on the MSE, maps the fraction of robots in each local state at one instant
to the global fitness at that instant. It is only a tool: :mod:`swarmkit.desired` maximises it to find the
desired local states S_des, so what matters is that it ranks swarm states the way F_g does. That is why it is
judged, as in the paper's Fig. 4, by the Pearson correlation between predicted and true F_g over each
validation run, and why the learning curve is "correlation versus number of training runs seen": the training
runs are streamed **in the run order of the dataset**, one after another, never revisited once the next run
has started.

Choices that differ from the original code (each a row of ``docs/fidelity.md``):

* the H x H hidden layers have their own weights (``tied_hidden=False``; the original applied one layer three
  times: ``tied_hidden=True`` reproduces it);
* mini-batches of ``batch_size`` samples of the current run, ``epochs`` shuffled passes over each run before
  the next (the original: batch size 1, one time-ordered pass), so that the paper's tiny learning rates learn
  in a few tens of thousands of Adam steps;
* the target is standardised with the training set's mean and standard deviation (``target_scaling``) and
  predictions are mapped back to F_g's units; the original regressed raw F_g;
* runs whose true F_g is constant are left out of the correlation and counted (the original counted them as a
  perfect 1.0).

Persistence: a torch ``state_dict`` (tensors only, loaded with ``weights_only=True``) plus a JSON sidecar with
everything needed to rebuild and to judge the model (architecture, hyper-parameters, target scaling, identity
of the training data, metrics, learning curve). No pickles.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import math
import os
import time
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import torch
from torch import nn

from swarmkit.data.io import atomic_path
from swarmkit.data.samples import RunSamples
from swarmkit.errors import SwarmkitError

#: Format tag and version of the JSON sidecar; bump the version when its meaning changes.
SIDECAR_FORMAT = "swarmkit.model1"
SIDECAR_VERSION = 1

#: Columns of :attr:`MicroMacroModel.learning_curve_` (and of the curve CSV files).
CURVE_COLUMNS = ("runs_seen", "set", "mean", "std", "n_runs", "n_constant_excluded")


# ------------------------------------------------------------------------------------------------------------
# Data: the Model 1 view of a dataset
# ------------------------------------------------------------------------------------------------------------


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


def hash_table(df: pd.DataFrame) -> str:
    """SHA-256 of a table's column names, dtypes and values, independent of pandas' row index.

    List-valued columns (the runs table's ``policy``) are hashed element by element, so two datasets with the
    same runs hash equal and any changed run (seed, swarm size, policy, fitness...) changes the hash.
    """
    h = hashlib.sha256(b"swarmkit.table.v1")
    for name in df.columns:
        col = df[name]
        h.update(str(name).encode())
        h.update(str(col.dtype).encode())
        if pd.api.types.is_numeric_dtype(col.dtype) or pd.api.types.is_bool_dtype(col.dtype):
            h.update(np.ascontiguousarray(col.to_numpy()).tobytes())
        else:
            for v in col.tolist():
                if isinstance(v, np.ndarray | list | tuple):
                    h.update(np.ascontiguousarray(np.asarray(v, dtype=np.float64)).tobytes())
                else:
                    h.update(repr(v).encode())
                h.update(b"\x00")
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


# ------------------------------------------------------------------------------------------------------------
# The network
# ------------------------------------------------------------------------------------------------------------


class MLP(nn.Module):
    """ReLU MLP: Linear(N, H), then ``layers`` Linear(H, H), each followed by ReLU, then Linear(H, 1).

    This is the original's depth (``fc_in`` + three applications of ``fc_mid`` + ``fc_out``). With
    ``tied=True`` the H x H layers share one weight matrix, exactly as the original did; by default each has
    its own, as the paper describes.
    """

    def __init__(self, n_inputs: int, hidden: int, layers: int, tied: bool = False) -> None:
        super().__init__()
        self.fc_in = nn.Linear(n_inputs, hidden)
        self.tied = tied
        self.layers = layers
        self.mid = nn.ModuleList([nn.Linear(hidden, hidden) for _ in range(1 if tied else layers)])
        self.fc_out = nn.Linear(hidden, 1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        x = torch.relu(self.fc_in(x))
        for i in range(self.layers):
            x = torch.relu(self.mid[0 if self.tied else i](x))
        return self.fc_out(x).squeeze(-1)

    def _linears(self) -> list[nn.Linear]:
        """The Linear layers in the order the forward pass applies them (a tied layer appears repeatedly)."""
        mids = [self.mid[0 if self.tied else i] for i in range(self.layers)]
        return [self.fc_in, *mids, self.fc_out]

    def mse_grad_(self, x: torch.Tensor, y: torch.Tensor) -> None:
        """Set every parameter's ``.grad`` to the gradient of the mean squared error on (x, y).

        The same gradient as ``mse_loss(self(x), y).backward()`` (the tests check it against autograd),
        written out for this one architecture: on these tiny networks the autograd engine's fixed cost per
        step is larger than the arithmetic, and training takes tens of thousands of steps.
        """
        with torch.no_grad():
            linears = self._linears()
            acts = [x]
            h = x
            for lin in linears[:-1]:
                h = torch.addmm(lin.bias, h, lin.weight.t()).clamp_(min=0.0)
                acts.append(h)
            out = torch.addmm(self.fc_out.bias, h, self.fc_out.weight.t())
            g = (out.squeeze(1) - y).mul_(2.0 / x.shape[0]).unsqueeze(1)  # dL/d(out), (B, 1)
            for lin in {id(m): m for m in linears}.values():
                lin.weight.grad = torch.zeros_like(lin.weight)
                lin.bias.grad = torch.zeros_like(lin.bias)
            for k in range(len(linears) - 1, -1, -1):
                lin = linears[k]
                lin.weight.grad.addmm_(g.t(), acts[k])
                lin.bias.grad.add_(g.sum(0))
                if k > 0:
                    g = torch.mm(g, lin.weight).mul_(acts[k] > 0)


@contextlib.contextmanager
def _torch_settings(threads: int, deterministic: bool = True) -> Iterator[None]:
    """Set torch's thread count and deterministic mode for a block, then restore the caller's settings."""
    old_threads = torch.get_num_threads()
    old_det = torch.are_deterministic_algorithms_enabled()
    torch.set_num_threads(max(1, int(threads)))
    torch.use_deterministic_algorithms(deterministic)
    try:
        yield
    finally:
        torch.set_num_threads(old_threads)
        torch.use_deterministic_algorithms(old_det)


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


@dataclass
class _Stacked:
    """A validation set prepared once for repeated evaluation during training."""

    name: str
    x: torch.Tensor
    y: np.ndarray
    offsets: np.ndarray


class MicroMacroModel:
    """Model 1, scikit-learn style: hyper-parameters in ``__init__``, learned state ends in ``_``.

    Args:
        n_states: number of local states N (network inputs).
        hidden: hidden layer width (paper Table 1: 30 for A, B1, B2; 100 for C).
        layers: number of H x H hidden layers after the input layer (3, the original's depth).
        lr: Adam learning rate (paper Table 1: 1e-5; 1e-6 for C).
        batch_size: samples per Adam step, drawn from the current run only (1 = the original).
        epochs: shuffled passes over each run before moving on to the next (1 = the original, unshuffled when
            ``batch_size == 1`` and ``shuffle`` is False).
        shuffle: shuffle each run's samples before each pass (the original went in time order).
        target_scaling: ``"standardize"`` (regress (F_g - mean) / std of the training set; predictions are
            mapped back) or ``"none"`` (raw F_g, as the original).
        tied_hidden: share one weight matrix between the H x H layers (the original's network).
        seed: seeds the weight initialisation and the shuffling (private generators; global RNG states of the
            caller are left untouched).
        threads: torch CPU threads used by fit and predict. Keep 1 for training: a step multiplies matrices
            of a few thousand numbers, and with 2 threads it measured 5-20x slower on the 2-core machines
            (thread hand-offs cost more than the arithmetic). Results are bit-identical for a given seed and
            thread count.
        case: the case study the model is for (recorded in the sidecar; loading checks it).
        keep_snapshots: keep the weights at every learning-curve point, so that the curve can later be
            computed on other data (the cross-case lines of Fig. 4).

    Learned attributes: ``net_``, ``target_mean_``, ``target_std_``, ``learning_curve_`` (DataFrame with
    :data:`CURVE_COLUMNS`), ``snapshots_`` (runs seen -> state_dict), ``runs_seen_``, ``n_steps_``,
    ``training_data_`` (identity of the training set), ``metrics_`` (final scores per validation set),
    ``fit_seconds_``.
    """

    def __init__(
        self,
        n_states: int,
        *,
        hidden: int = 30,
        layers: int = 3,
        lr: float = 1e-5,
        batch_size: int = 32,
        epochs: int = 10,
        shuffle: bool = True,
        target_scaling: str = "standardize",
        tied_hidden: bool = False,
        seed: int = 0,
        threads: int = 1,
        case: str | None = None,
        keep_snapshots: bool = True,
    ) -> None:
        self.n_states = n_states
        self.hidden = hidden
        self.layers = layers
        self.lr = lr
        self.batch_size = batch_size
        self.epochs = epochs
        self.shuffle = shuffle
        self.target_scaling = target_scaling
        self.tied_hidden = tied_hidden
        self.seed = seed
        self.threads = threads
        self.case = case
        self.keep_snapshots = keep_snapshots
        self._validate_params()

    # -- construction ----------------------------------------------------------------------------------------

    @classmethod
    def for_case(cls, case: str, **overrides: Any) -> MicroMacroModel:
        """A model with the case's N, hidden width and learning rate (paper Table 1); overrides win."""
        from swarmkit.cases import get_case

        c = get_case(case)
        params: dict[str, Any] = {"hidden": c.model1_hidden, "lr": c.model1_lr, "case": c.name}
        params.update({k: v for k, v in overrides.items() if v is not None})
        return cls(c.n_states, **params)

    def get_params(self) -> dict[str, Any]:
        """The hyper-parameters, as given to ``__init__``."""
        return {
            "n_states": self.n_states,
            "hidden": self.hidden,
            "layers": self.layers,
            "lr": self.lr,
            "batch_size": self.batch_size,
            "epochs": self.epochs,
            "shuffle": self.shuffle,
            "target_scaling": self.target_scaling,
            "tied_hidden": self.tied_hidden,
            "seed": self.seed,
            "threads": self.threads,
            "case": self.case,
            "keep_snapshots": self.keep_snapshots,
        }

    def _validate_params(self) -> None:
        checks = [
            ("n_states", isinstance(self.n_states, int) and self.n_states >= 1, "an integer >= 1"),
            ("hidden", isinstance(self.hidden, int) and self.hidden >= 1, "an integer >= 1"),
            ("layers", isinstance(self.layers, int) and self.layers >= 0, "an integer >= 0"),
            ("lr", isinstance(self.lr, int | float) and self.lr > 0, "a positive number"),
            ("batch_size", isinstance(self.batch_size, int) and self.batch_size >= 1, "an integer >= 1"),
            ("epochs", isinstance(self.epochs, int) and self.epochs >= 1, "an integer >= 1"),
            ("target_scaling", self.target_scaling in ("standardize", "none"), "'standardize' or 'none'"),
            ("threads", isinstance(self.threads, int) and self.threads >= 1, "an integer >= 1"),
            ("seed", isinstance(self.seed, int) and self.seed >= 0, "a non-negative integer"),
        ]
        for key, ok, expected in checks:
            if not ok:
                raise SwarmkitError(
                    f"Model 1 hyper-parameter {key}={getattr(self, key)!r}: expected {expected}"
                )

    def _build(self) -> MLP:
        """A freshly initialised network (PyTorch's default init), seeded without touching the global RNG."""
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(self.seed)
            return MLP(self.n_states, self.hidden, self.layers, self.tied_hidden)

    # -- training --------------------------------------------------------------------------------------------

    def fit(
        self,
        train_runs: RunSet | Iterable[RunSamples | tuple],
        validation_sets: Mapping[str, RunSet | Iterable] | Sequence[RunSet] | None = None,
        record_every: int = 10,
    ) -> MicroMacroModel:
        """Train on the runs in order; record validation correlations at least every ``record_every`` runs.

        The learning curve has a point before training (0 runs seen), one every ``record_every`` runs and one
        after the last run. Each point holds, per validation set, the mean and standard deviation over its
        runs of the per-run Pearson correlation, the number of runs used and the number of constant-F_g runs
        left out.
        """
        train = RunSet.of(train_runs, name="train", case=self.case)
        if train.n_runs == 0 or train.n_samples == 0:
            raise SwarmkitError(
                f"training set {train.path or train.name}: has no samples; expected at least one run"
            )
        self._check_width(train)
        if not isinstance(record_every, int) or record_every < 1:
            raise SwarmkitError(f"record_every={record_every!r}: expected an integer >= 1")
        vsets = self._prepare_validation(validation_sets)

        t0 = time.perf_counter()
        with _torch_settings(self.threads):
            net = self._build()
            _, y_all, _ = train.stacked()
            if self.target_scaling == "standardize":
                mean, std = float(y_all.mean()), float(y_all.std())
                std = std if std > 0 else 1.0
            else:
                mean, std = 0.0, 1.0
            self.net_, self.target_mean_, self.target_std_ = net, mean, std
            opt = torch.optim.Adam(net.parameters(), lr=self.lr, **_adam_kwargs())
            gen = torch.Generator().manual_seed(self.seed)
            curve: list[dict[str, Any]] = []
            self.snapshots_: dict[int, dict[str, torch.Tensor]] = {}
            self.n_steps_ = 0
            self._record(0, vsets, curve)
            for k, run in enumerate(train.runs, start=1):
                self._train_run(net, opt, gen, run)
                if k % record_every == 0 or k == train.n_runs:
                    self._record(k, vsets, curve)
            self.runs_seen_ = train.n_runs
        self.fit_seconds_ = time.perf_counter() - t0
        self.learning_curve_ = pd.DataFrame(curve, columns=list(CURVE_COLUMNS))
        self.training_data_ = train.identity()
        last = self.learning_curve_[self.learning_curve_.runs_seen == self.runs_seen_]
        self.metrics_ = {
            row.set: {c: _jsonable(getattr(row, c)) for c in CURVE_COLUMNS[2:]} for row in last.itertuples()
        }
        return self

    def _train_run(self, net: MLP, opt: torch.optim.Optimizer, gen: torch.Generator, run: RunSamples) -> None:
        x = torch.as_tensor(run.P_s, dtype=torch.float32)
        y = torch.as_tensor((run.F_g - self.target_mean_) / self.target_std_, dtype=torch.float32)
        n = run_length(run)
        bs = self.batch_size
        for _ in range(self.epochs):
            order = torch.randperm(n, generator=gen) if self.shuffle else torch.arange(n)
            xs, ys = x[order], y[order]
            for i in range(0, n, bs):
                net.mse_grad_(xs[i : i + bs], ys[i : i + bs])
                opt.step()
                self.n_steps_ += 1

    def _prepare_validation(self, validation_sets: Any) -> list[_Stacked]:
        if validation_sets is None:
            return []
        if isinstance(validation_sets, Mapping):
            items = [RunSet.of(v, name=str(k)) for k, v in validation_sets.items()]
            items = [
                RunSet(name=str(k), runs=s.runs, case=s.case, path=s.path, runs_hash=s.runs_hash)
                for k, s in zip(validation_sets, items, strict=True)
            ]
        else:
            items = [RunSet.of(v, name=f"vs{i + 1}") for i, v in enumerate(validation_sets)]
        names = [s.name for s in items]
        if len(set(names)) != len(names):
            raise SwarmkitError(f"validation set names must be distinct, got {names}")
        out = []
        for s in items:
            if s.n_runs == 0:
                raise SwarmkitError(f"validation set {s.path or s.name}: has no runs; expected at least one")
            self._check_width(s)
            x, y, offsets = s.stacked()
            out.append(_Stacked(s.name, torch.from_numpy(x), y, offsets))
        return out

    def _check_width(self, runs: RunSet) -> None:
        if runs.n_states != self.n_states:
            raise SwarmkitError(
                f"dataset {runs.path or runs.name}: has {runs.n_states} local states, "
                f"expected {self.n_states} (the model's input size)"
            )

    def _record(self, runs_seen: int, vsets: list[_Stacked], curve: list[dict[str, Any]]) -> None:
        if self.keep_snapshots:
            self.snapshots_[runs_seen] = {k: v.detach().clone() for k, v in self.net_.state_dict().items()}
        for vs in vsets:
            r, constant = pearson_per_run(self._forward(vs.x), vs.y, vs.offsets)
            curve.append({"runs_seen": runs_seen, "set": vs.name, **_summary(r, constant)})

    # -- inference -------------------------------------------------------------------------------------------

    def _check_fitted(self) -> None:
        if not hasattr(self, "net_"):
            raise SwarmkitError("Model 1 is not trained: call fit() or load a saved model first")

    def _forward(self, x: torch.Tensor, net: nn.Module | None = None) -> np.ndarray:
        """Predictions in F_g units for a float32 tensor of state fractions (no autograd)."""
        net = self.net_ if net is None else net
        with torch.no_grad():
            out = net(x).to(torch.float64).numpy()
        return out * self.target_std_ + self.target_mean_

    def predict(self, P_s: np.ndarray) -> np.ndarray:
        """Predicted F_g (float64, shape (n,)) for state-fraction rows P_s of shape (n, n_states)."""
        self._check_fitted()
        x = np.asarray(P_s, dtype=np.float32)
        if x.ndim == 1:
            x = x[None, :]
        if x.ndim != 2 or x.shape[1] != self.n_states:
            raise SwarmkitError(f"P_s has shape {np.shape(P_s)}: expected (n, {self.n_states})")
        with _torch_settings(self.threads):
            return self._forward(torch.from_numpy(np.ascontiguousarray(x)))

    def correlations(self, runs: RunSet | Iterable) -> pd.DataFrame:
        """Per-run table: run_id, n_samples, pearson (NaN if excluded), constant (F_g constant: excluded)."""
        self._check_fitted()
        rs = RunSet.of(runs)
        if rs.n_runs == 0:
            raise SwarmkitError(f"dataset {rs.path or rs.name}: has no runs; expected at least one")
        self._check_width(rs)
        x, y, offsets = rs.stacked()
        with _torch_settings(self.threads):
            r, constant = pearson_per_run(self._forward(torch.from_numpy(x)), y, offsets)
        return pd.DataFrame(
            {
                "run_id": [run.run_id for run in rs.runs],
                "n_samples": np.diff(offsets),
                "pearson": r,
                "constant": constant,
            }
        )

    def score(self, runs: RunSet | Iterable) -> float:
        """Mean Pearson correlation of predicted and true F_g over the runs (constant-F_g runs left out)."""
        df = self.correlations(runs)
        used = df.pearson[~df.constant]
        return float(used.mean()) if len(used) else float("nan")

    def curve_on(self, runs: RunSet, name: str | None = None) -> pd.DataFrame:
        """The learning curve on other data, from the training snapshots (Fig. 4's cross-case lines)."""
        self._check_fitted()
        if not getattr(self, "snapshots_", None):
            raise SwarmkitError(
                "this Model 1 kept no training snapshots (keep_snapshots=False); no curve to compute"
            )
        self._check_width(runs)
        x, y, offsets = runs.stacked()
        xt = torch.from_numpy(x)
        rows = []
        net = MLP(self.n_states, self.hidden, self.layers, self.tied_hidden)
        with _torch_settings(self.threads):
            for runs_seen in sorted(self.snapshots_):
                net.load_state_dict(self.snapshots_[runs_seen])
                r, constant = pearson_per_run(self._forward(xt, net), y, offsets)
                rows.append({"runs_seen": runs_seen, "set": name or runs.name, **_summary(r, constant)})
        return pd.DataFrame(rows, columns=list(CURVE_COLUMNS))

    # -- persistence -----------------------------------------------------------------------------------------

    def sidecar(self) -> dict[str, Any]:
        """The JSON sidecar's content (everything but the weights)."""
        self._check_fitted()
        curve = getattr(self, "learning_curve_", pd.DataFrame(columns=list(CURVE_COLUMNS)))
        return {
            "format": SIDECAR_FORMAT,
            "version": SIDECAR_VERSION,
            "case": self.case,
            "architecture": {
                "type": "mlp-relu",
                "n_inputs": self.n_states,
                "hidden": self.hidden,
                "layers": self.layers,
                "tied_hidden": self.tied_hidden,
                "n_outputs": 1,
            },
            "hyperparameters": self.get_params(),
            "normalisation": {
                "input": "none (state fractions, rows sum to 1)",
                "target": self.target_scaling,
                "target_mean": self.target_mean_,
                "target_std": self.target_std_,
            },
            "training_data": getattr(self, "training_data_", None),
            "training": {
                "runs_seen": getattr(self, "runs_seen_", None),
                "adam_steps": getattr(self, "n_steps_", None),
                "torch": torch.__version__,
            },
            "metrics": getattr(self, "metrics_", {}),
            "snapshots": sorted(getattr(self, "snapshots_", {}) or {}),
            "learning_curve": [{k: _jsonable(v) for k, v in row.items()} for row in curve.to_dict("records")],
        }

    def save(self, path: str | os.PathLike) -> tuple[Path, Path]:
        """Write the weights (``path``, a torch state_dict) and the sidecar (``path`` with suffix ``.json``).

        Both files are written to temporary files first and then renamed, so a failure leaves any previous
        model untouched. Returns the two paths.
        """
        self._check_fitted()
        path = Path(path)
        side = sidecar_path(path)
        tensors = {f"net.{k}": v.detach().clone() for k, v in self.net_.state_dict().items()}
        for runs_seen, sd in (getattr(self, "snapshots_", {}) or {}).items():
            tensors.update({f"snapshot.{runs_seen}.{k}": v for k, v in sd.items()})
        text = json.dumps(self.sidecar(), indent=2, allow_nan=True)
        with atomic_path(path) as tmp_pt, atomic_path(side) as tmp_js:
            buf = io.BytesIO()  # a file object: the zip's inner folder is then "archive", not the temp name
            torch.save(tensors, buf)
            tmp_pt.write_bytes(buf.getvalue())
            tmp_js.write_text(text + "\n", encoding="utf-8")
        return path, side

    @classmethod
    def load(
        cls, path: str | os.PathLike, *, case: str | None = None, cross_case: bool = False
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
        net = MLP(model.n_states, model.hidden, model.layers, model.tied_hidden)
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
                MLP(model.n_states, model.hidden, model.layers, model.tied_hidden).load_state_dict(sd)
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


# ------------------------------------------------------------------------------------------------------------
# Files
# ------------------------------------------------------------------------------------------------------------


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


def write_csv(df: pd.DataFrame, path: str | os.PathLike) -> Path:
    """Write a DataFrame as CSV atomically."""
    path = Path(path)
    with atomic_path(path) as tmp:
        df.to_csv(tmp, index=False)
    return path


def _jsonable(v: Any) -> Any:
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def _adam_kwargs() -> dict[str, Any]:
    """Fused CPU Adam where this torch has it: same update rule, a quarter of the per-step overhead."""
    return {"fused": True} if _fused_adam_available() else {}


def _fused_adam_available() -> bool:
    try:
        p = nn.Parameter(torch.zeros(1))
        p.grad = torch.zeros(1)
        torch.optim.Adam([p], lr=1e-3, fused=True).step()
        return True
    except (RuntimeError, TypeError):
        return False


# ------------------------------------------------------------------------------------------------------------
# Evaluation and the pipeline steps
# ------------------------------------------------------------------------------------------------------------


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
            "F_pred": model.predict(run.P_s),
            "pearson": pearson,
        }
    )


def curve_path(model_path: str | os.PathLike) -> Path:
    """Default place of a model's learning curve: ``learning_curve.csv`` in the model file's folder."""
    return Path(model_path).parent / "learning_curve.csv"


def train_model1(
    train_dir: str | os.PathLike,
    validate_dirs: Sequence[str | os.PathLike],
    out: str | os.PathLike,
    *,
    names: Sequence[str] | None = None,
    case: str | None = None,
    cross_case: bool = False,
    record_every: int = 10,
    curve_out: str | os.PathLike | None = None,
    **hyper: Any,
) -> MicroMacroModel:
    """The ``train-model1`` step: read the data, train, write ``out`` (.pt), its sidecar and its curve CSV.

    Args:
        train_dir: the training dataset folder; its case picks N, the hidden width and the learning rate.
        validate_dirs: validation dataset folders (VS1, VS2, VS3...), recorded along the learning curve.
        out: the weights file (``model1.pt``); the sidecar (``model1.json``) is written beside it.
        names: names of the validation sets in the curve (default: each dataset's name).
        case: if given, the training data must be of this case.
        cross_case: allow validation sets of another case (with the same number of states).
        record_every: learning-curve resolution, in training runs.
        curve_out: the learning curve's CSV (default :func:`curve_path`: ``learning_curve.csv`` beside
            ``out``).
        **hyper: hyper-parameters of :class:`MicroMacroModel` (None values keep the case's defaults).

    All inputs are read and checked before anything is written.
    """
    train = load_runs(train_dir, name="train", case=case)
    if names is not None and len(names) != len(validate_dirs):
        raise SwarmkitError(
            f"--names has {len(names)} name(s) for {len(validate_dirs)} validation folder(s); "
            "expected one each"
        )
    vsets: dict[str, RunSet] = {}
    for i, folder in enumerate(validate_dirs):
        vs = load_runs(folder, name=None if names is None else names[i])
        if vs.case != train.case and not cross_case:
            raise SwarmkitError(
                f"dataset {folder}: holds case {vs.case!r} runs but the training data {train_dir} is case "
                f"{train.case!r} (pass --cross-case to validate on another case)"
            )
        if vs.name in vsets:
            raise SwarmkitError(
                f"dataset {folder}: validation set name {vs.name!r} is used twice; pass --names"
            )
        vsets[vs.name] = vs
    model = MicroMacroModel.for_case(str(train.case), **hyper)
    model.fit(train, vsets, record_every=record_every)
    curve = model.learning_curve_
    with atomic_path(curve_path(out) if curve_out is None else curve_out) as tmp:
        curve.to_csv(tmp, index=False)
        model.save(out)
    return model


def evaluate_model1(
    model_path: str | os.PathLike,
    data_dir: str | os.PathLike,
    out: str | os.PathLike | None = None,
    *,
    cross_case: bool = False,
    curve: bool = False,
    name: str | None = None,
    prediction_out: str | os.PathLike | None = None,
    prediction_run: int | None = None,
) -> pd.DataFrame:
    """The ``evaluate-model1`` step: a saved model on one dataset.

    Writes ``out`` (CSV), if given: per-run correlations of the final model, or with ``curve`` the learning
    curve on this dataset from the model's training snapshots (Fig. 4's cross-case lines); and
    ``prediction_out`` (CSV), if given: the times, true and predicted F_g of one run (Fig. 5;
    :func:`sample_prediction`, the run of median correlation unless ``prediction_run``). At least one of the
    two is required. Returns the scores or the curve.
    """
    if out is None and prediction_out is None:
        raise SwarmkitError("evaluate-model1: nothing to write; give --out and/or --prediction-out")
    meta = read_sidecar(model_path)
    runs = load_runs(data_dir, name=name)
    model = MicroMacroModel.load(model_path, case=runs.case, cross_case=cross_case)
    check_case(model, runs, cross_case=cross_case)
    table = model.curve_on(runs, name) if curve else model.correlations(runs)
    if not curve:
        table.insert(0, "set", runs.name)
        table.insert(0, "model_case", meta.get("case"))
    sample = sample_prediction(model, runs, prediction_run) if prediction_out is not None else None
    with contextlib.ExitStack() as stack:
        if out is not None:
            table.to_csv(stack.enter_context(atomic_path(out)), index=False)
        if sample is not None:
            sample.to_csv(stack.enter_context(atomic_path(prediction_out)), index=False)
    return table


__all__ = [
    "CURVE_COLUMNS",
    "MLP",
    "MicroMacroModel",
    "RunSamples",
    "RunSet",
    "is_constant",
    "run_length",
    "check_case",
    "curve_path",
    "evaluate",
    "evaluate_model1",
    "hash_table",
    "load_runs",
    "pearson_per_run",
    "read_sidecar",
    "sample_prediction",
    "sidecar_path",
    "train_model1",
    "write_csv",
]
