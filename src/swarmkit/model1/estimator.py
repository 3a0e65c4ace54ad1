"""Model 1: the micro-macro network F_nn(P_s(t)) -> F_g(t) (paper §"Model 1: Micro-macro ... model").

A small ReLU MLP, trained with Adam on the MSE, maps the fraction of robots in each local state at one instant
to the global fitness at that instant. It is only a tool: :mod:`swarmkit.desired.search` maximises it to find
the desired local states S_des, so what matters is that it ranks swarm states the way F_g does. That is why it
is judged, as in the paper's Fig. 4, by the Pearson correlation between predicted and true F_g over each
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

Layout: the network is :mod:`swarmkit.model1.network`, the files :mod:`swarmkit.model1.files`, Model 1's view
of a dataset :mod:`swarmkit.data.runs`, the pipeline steps :mod:`swarmkit.steps.model1`.
:meth:`MicroMacroModel.partial_fit` trains the live network further on new runs (the hybrid evolution's use);
:meth:`MicroMacroModel.fit` is ``partial_fit`` once per training run.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import torch
from torch import nn

from swarmkit.data.runs import RunSet, _as_run, sample_pairs
from swarmkit.data.samples import RunSamples
from swarmkit.errors import SwarmkitError, check_is_fitted, is_fitted
from swarmkit.model1 import files as model1_files
from swarmkit.model1.evaluation import _summary, check_case, evaluate, pearson_per_run, sample_prediction
from swarmkit.model1.files import CURVE_COLUMNS, jsonable
from swarmkit.model1.memory import ARCHITECTURES, MEMORY_TIMESCALES, held, memory_inputs
from swarmkit.model1.network import MLP, adam_kwargs, pack_weights, torch_settings, unpack_weights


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
        hidden: hidden layer width (paper Table 1: 30 for A, B1, B2; 100 for C). No default: Table 1's
            values are the case modules' (``CaseStudy.model1_hidden``, :meth:`for_case`).
        layers: number of H x H hidden layers after the input layer (3, the original's depth).
        lr: Adam learning rate (paper Table 1: 1e-5; 1e-6 for C's feed-forward network, where C's module
            now sets 1e-5 for its memory network: src/swarmkit/cases/c.py). No default: the case modules'
            values (``CaseStudy.model1_lr``, :meth:`for_case`), the hybrid's its own setting
            (``EvolutionSettings.model1_lr``).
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
        architecture: ``"feedforward"`` (the paper's: P_s(t) in) or ``"memory"`` (P_s(t) and its moving
            averages over :data:`~swarmkit.model1.memory.MEMORY_TIMESCALES` in, :mod:`swarmkit.model1.memory`;
            runs must then carry their sample times, and :meth:`predict` answers for a swarm that has held
            each row of P_s).

    Learned attributes: ``net_``, ``target_mean_``, ``target_std_``, ``learning_curve_`` (DataFrame with
    :data:`CURVE_COLUMNS`), ``snapshots_`` (runs seen -> state_dict), ``runs_seen_``, ``n_steps_``,
    ``training_data_`` (identity of the training set), ``metrics_`` (final scores per validation set),
    ``fit_seconds_``.
    """

    #: What :func:`swarmkit.errors.check_is_fitted` looks for, and what it says when it is missing.
    FITTED_ATTRIBUTES = ("net_",)
    NOT_FITTED = "Model 1 is not trained: call fit() or load a saved model first"

    def __init__(
        self,
        n_states: int,
        *,
        hidden: int,
        layers: int = 3,
        lr: float,
        batch_size: int = 32,
        epochs: int = 10,
        shuffle: bool = True,
        target_scaling: str = "standardize",
        tied_hidden: bool = False,
        seed: int = 0,
        threads: int = 1,
        case: str | None = None,
        keep_snapshots: bool = True,
        architecture: str = "feedforward",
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
        self.architecture = architecture
        self._validate_params()

    # -- construction ----------------------------------------------------------------------------------------

    @classmethod
    def for_case(cls, case: str, **overrides: Any) -> MicroMacroModel:
        """A model with the case's N, hidden width and learning rate (paper Table 1); overrides win."""
        from swarmkit.cases import get_case

        c = get_case(case)
        params: dict[str, Any] = {
            "hidden": c.model1_hidden,
            "lr": c.model1_lr,
            "architecture": c.model1_architecture,
            "case": c.name,
        }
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
            "architecture": self.architecture,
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
            ("architecture", self.architecture in ARCHITECTURES, " or ".join(map(repr, ARCHITECTURES))),
        ]
        for key, ok, expected in checks:
            if not ok:
                raise SwarmkitError(
                    f"Model 1 hyper-parameter {key}={getattr(self, key)!r}: expected {expected}"
                )

    @property
    def n_inputs(self) -> int:
        """The network's input width: N (feed-forward) or N x (1 + time-scales) (memory)."""
        return self.n_states * (1 + len(self._timescales()))

    def _timescales(self) -> tuple[float, ...]:
        return MEMORY_TIMESCALES if self.architecture == "memory" else ()

    def _inputs(self, run: RunSamples) -> np.ndarray:
        """The network input of every sample of one run (float32): P_s, and for memory its averages."""
        if self.architecture == "memory":
            return memory_inputs(run.P_s, run.times, self._timescales())
        return np.asarray(run.P_s, dtype=np.float32)

    def _stacked(self, runs: RunSet) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`RunSet.stacked` with this model's inputs (each run's history its own)."""
        x, y, offsets = runs.stacked()
        if self.architecture == "memory" and runs.runs:
            x = np.concatenate([self._inputs(r) for r in runs.runs])
        return x, y, offsets

    def _forward_states(self, P_s: np.ndarray) -> np.ndarray:
        """F_g for rows of state fractions (float32, (n, N)); a memory model is given them as held."""
        x = held(P_s, len(self._timescales())) if self.architecture == "memory" else P_s
        return self._forward(torch.from_numpy(np.ascontiguousarray(x, dtype=np.float32)))

    def _build(self) -> MLP:
        """A freshly initialised network (PyTorch's default init), seeded without touching the global RNG."""
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(self.seed)
            return MLP(self.n_inputs, self.hidden, self.layers, self.tied_hidden)

    # -- training --------------------------------------------------------------------------------------------

    def fit(
        self,
        train_runs: RunSet | Iterable[RunSamples | tuple],
        validation_sets: Mapping[str, RunSet | Iterable] | Sequence[RunSet] | None = None,
        record_every: int = 10,
        on_progress: Callable[[int, int], None] | None = None,
    ) -> MicroMacroModel:
        """Train on the runs in order; record validation correlations at least every ``record_every`` runs.

        The learning curve has a point before training (0 runs seen), one every ``record_every`` runs and one
        after the last run. Each point holds, per validation set, the mean and standard deviation over its
        runs of the per-run Pearson correlation, the number of runs used and the number of constant-F_g runs
        left out. ``on_progress`` is called with (training runs done, training runs) after the first point
        and after each run's point, if any (the job's progress record; it changes nothing).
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
        with torch_settings(self.threads):
            for attr in ("opt_", "gen_"):  # fit starts afresh; partial_fit continues what fit left
                self.__dict__.pop(attr, None)
            _, y_all, _ = train.stacked()
            self._start(y_all)
            curve: list[dict[str, Any]] = []
            self.snapshots_: dict[int, dict[str, torch.Tensor]] = {}
            self._record(0, vsets, curve)
            if on_progress is not None:
                on_progress(0, train.n_runs)
            for k, run in enumerate(train.runs, start=1):
                self.partial_fit([run])
                if k % record_every == 0 or k == train.n_runs:
                    self._record(k, vsets, curve)
                if on_progress is not None:
                    on_progress(k, train.n_runs)
            self.runs_seen_ = train.n_runs
        self.fit_seconds_ = time.perf_counter() - t0
        self.learning_curve_ = pd.DataFrame(curve, columns=list(CURVE_COLUMNS))
        self.training_data_ = train.identity()
        last = self.learning_curve_[self.learning_curve_.runs_seen == self.runs_seen_]
        self.metrics_ = {
            row.set: {c: jsonable(getattr(row, c)) for c in CURVE_COLUMNS[2:]} for row in last.itertuples()
        }
        return self

    def _start(self, y: np.ndarray) -> None:
        """A fresh network, Adam and batch-order generator; the target scaling from the samples ``y``."""
        if self.target_scaling == "standardize" and len(y):
            mean, std = float(np.mean(y)), float(np.std(y))
            std = std if std > 0 else 1.0
        else:
            mean, std = 0.0, 1.0
        self.net_, self.target_mean_, self.target_std_ = self._build(), mean, std
        self.opt_ = torch.optim.Adam(self.net_.parameters(), lr=self.lr, **adam_kwargs())
        self.gen_ = torch.Generator().manual_seed(self.seed)
        self.n_steps_ = 0

    def partial_fit(self, runs: RunSet | Iterable[Any], *, max_samples: int | None = None) -> MicroMacroModel:
        """Train the current network further on a batch of runs (scikit-learn's ``partial_fit``).

        ``runs``: a RunSet, RunSamples / ``(run_id, times, P_s, F_g)`` tuples, or ``(P_s, F_g)`` pairs. Their
        samples are pooled: ``epochs`` passes, each over the pool in an order shuffled across the whole batch
        (``shuffle``), in mini-batches of ``batch_size``, with the hand-written gradient
        (:meth:`swarmkit.model1.network.MLP.mse_grad_`) and the persistent Adam. ``max_samples`` caps each
        pass (the first ``max_samples`` of the shuffled order: a random subset).

        The first call starts the network, Adam and the batch-order generator from ``seed`` and fixes the
        target scaling from its own samples; later calls keep all of it, so that later batches refine rather
        than rescale the network. :meth:`fit` is this method called once per training run, after the
        scaling has been taken from the whole training set. Returns ``self``.
        """
        pairs = self._pairs(runs)
        y_np = np.concatenate([f for _, f in pairs]) if pairs else np.zeros(0)
        with torch_settings(self.threads):
            if not hasattr(self, "opt_"):
                if not is_fitted(self):
                    self._start(y_np)
                else:  # a loaded model: its weights and scaling, a fresh Adam
                    self.opt_ = torch.optim.Adam(self.net_.parameters(), lr=self.lr, **adam_kwargs())
                    self.gen_ = torch.Generator().manual_seed(self.seed)
                    self.n_steps_ = int(getattr(self, "n_steps_", None) or 0)
            if not len(y_np):
                return self
            if len(pairs) == 1:
                x = torch.as_tensor(pairs[0][0], dtype=torch.float32)
            else:
                x = torch.from_numpy(np.concatenate([p for p, _ in pairs]).astype(np.float32))
            y = torch.as_tensor((y_np - self.target_mean_) / self.target_std_, dtype=torch.float32)
            n = int(y.shape[0])
            bs = self.batch_size
            net, opt = self.net_, self.opt_
            for _ in range(self.epochs):
                order = torch.randperm(n, generator=self.gen_) if self.shuffle else torch.arange(n)
                if max_samples is not None:
                    order = order[:max_samples]
                xs, ys = x[order], y[order]
                for i in range(0, len(order), bs):
                    net.mse_grad_(xs[i : i + bs], ys[i : i + bs])
                    opt.step()
                    self.n_steps_ += 1
        return self

    def _pairs(self, runs: Any) -> list[tuple[np.ndarray, np.ndarray]]:
        """``(network input, F_g)`` of every non-empty run (:func:`~swarmkit.data.runs.sample_pairs` for a
        feed-forward model; a memory model needs whole runs with their times, not bare ``(P_s, F_g)``
        pairs)."""
        if self.architecture != "memory":
            return sample_pairs(runs)
        items = runs.runs if isinstance(runs, RunSet) else [runs] if isinstance(runs, RunSamples) else runs
        out = []
        for r in items:
            if isinstance(r, tuple) and len(r) == 2:
                raise SwarmkitError(
                    "Model 1 with memory needs runs with their sample times (RunSamples or (run_id, times, "
                    "P_s, F_g)), not (P_s, F_g) pairs"
                )
            run = _as_run(r)
            if len(run.F_g):
                out.append((self._inputs(run), np.asarray(run.F_g, dtype=np.float64)))
        return out

    # -- training state (checkpoints of a partial_fit in progress) --------------------------------

    def training_state(self) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
        """JSON scalars and arrays (weights, Adam moments, batch-order generator) that
        :meth:`set_training_state` restores exactly: a partial_fit interrupted and resumed gives the same
        network as one that was not."""
        check_is_fitted(self)
        if not hasattr(self, "opt_"):
            raise SwarmkitError("Model 1 has no training in progress: call partial_fit() first")
        arrays = {f"net/{k}": v.detach().numpy().copy() for k, v in self.net_.state_dict().items()}
        names: dict[str, list[str]] = {}
        for idx, st in self.opt_.state_dict()["state"].items():
            names[str(idx)] = sorted(st)
            for key, value in st.items():
                arrays[f"adam/{idx}/{key}"] = np.asarray(
                    value.detach().numpy() if hasattr(value, "numpy") else value
                )
        arrays["generator"] = self.gen_.get_state().numpy().copy()
        meta = {
            "target_mean": self.target_mean_,
            "target_std": self.target_std_,
            "n_steps": self.n_steps_,
            "adam_state": names,
        }
        return meta, arrays

    def set_training_state(
        self, meta: Mapping[str, Any], arrays: Mapping[str, np.ndarray]
    ) -> MicroMacroModel:
        """Restore what :meth:`training_state` returned (a fresh model of the same hyper-parameters)."""
        self._start(np.zeros(0))
        sd = {k[4:]: torch.from_numpy(np.array(v)) for k, v in arrays.items() if k.startswith("net/")}
        self.net_.load_state_dict(sd)
        opt = self.opt_.state_dict()
        opt["state"] = {
            int(idx): {key: torch.from_numpy(np.array(arrays[f"adam/{idx}/{key}"])) for key in keys}
            for idx, keys in meta["adam_state"].items()
        }
        self.opt_.load_state_dict(opt)
        self.gen_.set_state(torch.from_numpy(np.array(arrays["generator"], dtype=np.uint8)))
        self.target_mean_ = float(meta["target_mean"])
        self.target_std_ = float(meta["target_std"])
        self.n_steps_ = int(meta["n_steps"])
        return self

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
            x, y, offsets = self._stacked(s)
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

    def _forward(self, x: torch.Tensor, net: nn.Module | None = None) -> np.ndarray:
        """Predictions in F_g units for a float32 tensor of state fractions (no autograd)."""
        net = self.net_ if net is None else net
        with torch.no_grad():
            out = net(x).to(torch.float64).numpy()
        return out * self.target_std_ + self.target_mean_

    def predict(self, P_s: np.ndarray) -> np.ndarray:
        """Predicted F_g (float64, shape (n,)) for state-fraction rows P_s of shape (n, n_states).

        Each row is one swarm; a memory model answers for a swarm that has held that distribution long
        enough for its averages to equal it (:func:`swarmkit.model1.memory.held`). For a run's own
        history use :meth:`predict_run`."""
        check_is_fitted(self)
        x = np.asarray(P_s, dtype=np.float32)
        if x.ndim == 1:
            x = x[None, :]
        if x.ndim != 2 or x.shape[1] != self.n_states:
            raise SwarmkitError(f"P_s has shape {np.shape(P_s)}: expected (n, {self.n_states})")
        with torch_settings(self.threads):
            return self._forward_states(x)

    def predict_run(self, run: RunSamples | tuple) -> np.ndarray:
        """Predicted F_g at every sample of one run (for a memory model, from the run's history so far)."""
        check_is_fitted(self)
        r = _as_run(run)
        if r.P_s.ndim != 2 or r.P_s.shape[1] != self.n_states:
            raise SwarmkitError(f"the run's P_s has shape {np.shape(r.P_s)}: expected (n, {self.n_states})")
        with torch_settings(self.threads):
            return self._forward(torch.from_numpy(self._inputs(r)))

    def correlations(self, runs: RunSet | Iterable) -> pd.DataFrame:
        """Per-run table: run_id, n_samples, pearson (NaN if excluded), constant (F_g constant: excluded)."""
        check_is_fitted(self)
        rs = RunSet.of(runs)
        if rs.n_runs == 0:
            raise SwarmkitError(f"dataset {rs.path or rs.name}: has no runs; expected at least one")
        self._check_width(rs)
        x, y, offsets = self._stacked(rs)
        with torch_settings(self.threads):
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
        check_is_fitted(self)
        if not getattr(self, "snapshots_", None):
            raise SwarmkitError(
                "this Model 1 kept no training snapshots (keep_snapshots=False); no curve to compute"
            )
        self._check_width(runs)
        x, y, offsets = self._stacked(runs)
        xt = torch.from_numpy(x)
        rows = []
        net = MLP(self.n_inputs, self.hidden, self.layers, self.tied_hidden)
        with torch_settings(self.threads):
            for runs_seen in sorted(self.snapshots_):
                net.load_state_dict(self.snapshots_[runs_seen])
                r, constant = pearson_per_run(self._forward(xt, net), y, offsets)
                rows.append({"runs_seen": runs_seen, "set": name or runs.name, **_summary(r, constant)})
        return pd.DataFrame(rows, columns=list(CURVE_COLUMNS))

    # -- learned state ---------------------------------------------------------------------------------------

    #: The learned attributes that :meth:`state_dict` holds besides the network (``net_``, ``snapshots_``).
    LEARNED = ("target_mean_", "target_std_", "training_data_", "metrics_", "runs_seen_", "n_steps_")

    def state_dict(self) -> dict[str, Any]:
        """The learned state, scikit-learn style (every learned attribute ends in ``_``; a model that is not
        fitted raises :class:`~swarmkit.errors.NotFittedError`): ``tensors``, the network's weights
        (``net.<name>``) and the learning curve's snapshots (``snapshot.<runs seen>.<name>``), and
        ``learned``, the other learned attributes (:data:`LEARNED`, JSON-able) and the learning curve as
        records. :meth:`load_state_dict` restores it; :mod:`swarmkit.model1.files` writes it to disk."""
        check_is_fitted(self)
        tensors = pack_weights(self.net_.state_dict(), getattr(self, "snapshots_", {}) or {})
        learned = {name: getattr(self, name, None) for name in self.LEARNED}
        curve = getattr(self, "learning_curve_", pd.DataFrame(columns=list(CURVE_COLUMNS)))
        learned["learning_curve_"] = curve.to_dict("records")
        return {"tensors": tensors, "learned": learned}

    def load_state_dict(self, state: Mapping[str, Any]) -> MicroMacroModel:
        """Set every learned attribute from ``state`` (what :meth:`state_dict` returned): a SwarmkitError when
        the weights do not fit this model's architecture or a learned value is missing; returns self."""
        tensors, learned = state.get("tensors"), state.get("learned")
        if not isinstance(tensors, Mapping) or not isinstance(learned, Mapping):
            raise SwarmkitError("Model 1 state: expected a mapping with 'tensors' and 'learned'")
        missing = [k for k in ("target_mean_", "target_std_") if learned.get(k) is None]
        if missing:
            raise SwarmkitError(f"Model 1 state: no {', '.join(missing)}; expected the target scaling")
        main, snaps = unpack_weights(tensors)
        net = self._build()
        try:
            net.load_state_dict(main)
            for sd in snaps.values():
                self._build().load_state_dict(sd)
        except RuntimeError as exc:
            first = str(exc).splitlines()[0]
            raise SwarmkitError(f"weights do not fit the architecture ({first})") from None
        self.net_ = net
        self.snapshots_ = snaps
        for name in self.LEARNED:
            setattr(self, name, learned.get(name))
        self.target_mean_ = float(learned["target_mean_"])
        self.target_std_ = float(learned["target_std_"])
        self.learning_curve_ = pd.DataFrame(learned.get("learning_curve_") or [], columns=list(CURVE_COLUMNS))
        return self

    # -- persistence -----------------------------------------------------------------------------------------

    def sidecar(self) -> dict[str, Any]:
        """The JSON sidecar's content (everything but the weights; :func:`swarmkit.model1.files.sidecar`)."""
        return model1_files.sidecar(self)

    def save(self, path: str | os.PathLike) -> tuple[Path, Path]:
        """Write the weights (``path``) and the sidecar (``path`` with suffix ``.json``), atomically."""
        return model1_files.save(self, path)

    @classmethod
    def load(
        cls, path: str | os.PathLike, *, case: str | None = None, cross_case: bool = False
    ) -> MicroMacroModel:
        """Load a saved model; with ``case`` given, refuse a model of another case unless ``cross_case``."""
        return model1_files.load(cls, path, case=case, cross_case=cross_case)


__all__ = [
    "CURVE_COLUMNS",
    "MicroMacroModel",
    "check_case",
    "evaluate",
    "pearson_per_run",
    "sample_prediction",
]
