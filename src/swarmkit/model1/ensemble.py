"""K Model 1 networks trained side by side: the evidence for the confidence rule on S_des.

Why (docs/optimisation.md §4): case C's network learns little from P_s(t) at Table 1's learning rate, so the
effect it gives a rarely occupied state depends on its training seed. A state should enter S_des only when
networks trained from different seeds agree that its effect is positive (:mod:`swarmkit.desired.ensemble`),
which needs K networks. Trained one after the other they cost K trainings; the networks are tiny, so each
Adam step is mostly fixed per-call overhead, and stacking the K networks into batched products
(:func:`swarmkit.model1.network.stacked_mse_grad_`) trains them for little more than the price of one.

Each member is the network :meth:`MicroMacroModel.fit` would train with the same seed: the same start
(``_start``: initial weights, target scaling, batch-order generator), the same order of runs and epochs as
``fit``'s calls of ``partial_fit``, the same per-parameter Adam (Adam is elementwise, so one optimiser over
the stacked tensors is K independent optimisers). Only the summation order of the batched products differs,
so the weights agree to float32 rounding (the test compares them).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Mapping, Sequence

import pandas as pd
import torch
from torch import nn

from swarmkit.data.runs import RunSet, run_length
from swarmkit.data.samples import RunSamples
from swarmkit.errors import SwarmkitError
from swarmkit.model1.estimator import CURVE_COLUMNS, MicroMacroModel
from swarmkit.model1.network import adam_kwargs, stacked_mse_grad_, torch_settings

#: The hyper-parameters the members of one ensemble must share (only the seed may differ).
SHARED = (
    "n_states", "hidden", "layers", "lr", "batch_size", "epochs", "shuffle", "target_scaling", "case",
    "architecture",
)  # fmt: skip


def check_members(models: Sequence[MicroMacroModel], names: Sequence[str] | None = None) -> None:
    """Refuse an ensemble whose members differ in anything but the seed, or repeat a seed (equal seeds
    train equal networks); ``names`` (files, say) name the members in the message."""
    names = [f"member {k}" for k in range(len(models))] if names is None else [str(n) for n in names]
    first = models[0].get_params()
    for name, m in zip(names[1:], models[1:], strict=True):
        diff = [k for k in SHARED if m.get_params()[k] != first[k]]
        if diff:
            raise SwarmkitError(
                f"ensemble members differ in {', '.join(diff)}: {name} against {names[0]}; "
                "only the seed may differ"
            )
    seeds = [m.seed for m in models]
    if len(set(seeds)) != len(seeds):
        raise SwarmkitError(
            f"ensemble seeds {seeds} of {names} repeat: they must be distinct "
            "(equal seeds train equal networks)"
        )


def fit_ensemble(
    models: Sequence[MicroMacroModel],
    train_runs: RunSet | Iterable[RunSamples | tuple],
    validation_sets: Mapping[str, RunSet | Iterable] | None = None,
    on_progress: Callable[[int, int], None] | None = None,
) -> list[MicroMacroModel]:
    """Train every model of ``models`` (one recipe, distinct seeds) on the same runs, together.

    The models are fitted in place and returned. Their learning curve holds the points before and after
    training (no intermediate snapshots: a member serves the S_des query; Fig. 4 shows Model 1's own curve).
    ``validation_sets`` (name -> runs) gives each member its final correlations in ``metrics_``. A member
    can be trained further with ``partial_fit`` (it starts a fresh Adam, as a loaded model does).
    ``on_progress`` is called with (training runs done, training runs) before the first and after each.
    """
    if not models:
        raise SwarmkitError("fit_ensemble: no models given; expected at least one")
    check_members(models)
    if any(m.tied_hidden for m in models):
        raise SwarmkitError("fit_ensemble: tied hidden layers are not supported; train those one by one")
    ref = models[0]
    train = RunSet.of(train_runs, name="train", case=ref.case)
    if train.n_runs == 0 or train.n_samples == 0:
        raise SwarmkitError(
            f"training set {train.path or train.name}: has no samples; expected at least one run"
        )
    ref._check_width(train)

    t0 = time.perf_counter()
    with torch_settings(ref.threads):
        _, y_all, _ = train.stacked()
        for m in models:
            m._start(y_all)  # weights, scaling and generator exactly as fit() starts them
        layers = list(zip(*(m.net_._linears() for m in models), strict=True))
        weights = [nn.Parameter(torch.stack([lin.weight.detach() for lin in group])) for group in layers]
        biases = [nn.Parameter(torch.stack([lin.bias.detach() for lin in group])) for group in layers]
        opt = torch.optim.Adam([*weights, *biases], lr=ref.lr, **adam_kwargs())
        gens = [m.gen_ for m in models]
        n_steps = 0
        if on_progress is not None:
            on_progress(0, train.n_runs)
        for k, run in enumerate(train.runs, start=1):
            n_steps += _train_run(weights, biases, opt, gens, run, ref)
            if on_progress is not None:
                on_progress(k, train.n_runs)
        for k, m in enumerate(models):
            with torch.no_grad():
                for lin, w, b in zip(m.net_._linears(), weights, biases, strict=True):
                    lin.weight.copy_(w[k])
                    lin.bias.copy_(b[k])
            for attr in ("opt_", "gen_"):  # the stacked Adam is not the member's own
                m.__dict__.pop(attr, None)
            m.snapshots_ = {}
            m.n_steps_ = n_steps
            m.runs_seen_ = train.n_runs
            m.training_data_ = train.identity()
    seconds = time.perf_counter() - t0
    for m in models:
        m.fit_seconds_ = seconds
        m.keep_snapshots = False
        vsets = m._prepare_validation(validation_sets)
        curve: list[dict] = []
        m._record(train.n_runs, vsets, curve)
        m.learning_curve_ = pd.DataFrame(curve, columns=list(CURVE_COLUMNS))
        m.metrics_ = {row["set"]: {c: row[c] for c in CURVE_COLUMNS[2:]} for row in curve}
    return list(models)


def _train_run(
    weights: list[nn.Parameter],
    biases: list[nn.Parameter],
    opt: torch.optim.Optimizer,
    gens: list[torch.Generator],
    run: RunSamples,
    ref: MicroMacroModel,
) -> int:
    """``ref.epochs`` passes over one run for every member, each in its own shuffled order (``partial_fit``'s
    loop for one run, with a member axis)."""
    x = torch.as_tensor(ref._inputs(run), dtype=torch.float32)
    y = torch.as_tensor((run.F_g - ref.target_mean_) / ref.target_std_, dtype=torch.float32)
    n = run_length(run)
    bs = ref.batch_size
    steps = 0
    for _ in range(ref.epochs):
        if ref.shuffle:
            order = torch.stack([torch.randperm(n, generator=g) for g in gens])
        else:
            order = torch.arange(n).expand(len(gens), n)
        xs, ys = x[order], y[order]  # (K, n, N), (K, n)
        for i in range(0, n, bs):
            stacked_mse_grad_(weights, biases, xs[:, i : i + bs], ys[:, i : i + bs])
            opt.step()
            steps += 1
    return steps


__all__ = ["SHARED", "check_members", "fit_ensemble"]
