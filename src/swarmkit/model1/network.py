"""Model 1's network: a small ReLU MLP with a hand-written MSE gradient, and the torch settings for it.

Kept apart from the estimator (:mod:`swarmkit.model1.estimator`) because two trainers share it: ``fit`` over a
dataset and ``partial_fit`` inside the hybrid evolution, and both want the same fast gradient, the same Adam
and the same thread discipline (one helper, :func:`torch_settings`, for every torch caller)."""

from __future__ import annotations

import contextlib
import functools
from collections.abc import Iterator, Mapping
from typing import Any

import torch
from torch import nn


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


def stacked_mse_grad_(
    weights: list[torch.Tensor], biases: list[torch.Tensor], x: torch.Tensor, y: torch.Tensor
) -> None:
    """:meth:`MLP.mse_grad_` for K networks of one architecture at once, their layers stacked on a leading
    member axis: ``weights[l]`` (K, out, in), ``biases[l]`` (K, out), ``x`` (K, B, N), ``y`` (K, B).

    Why: an ensemble of tiny networks (:mod:`swarmkit.model1.ensemble`) spends most of each Adam step in
    fixed per-call overhead, and one batched product (``torch.bmm``) per layer trains K of them for little
    more than the price of one. Kept beside :meth:`MLP.mse_grad_` so the two gradients stay one recipe (the
    tests compare both with autograd). Untied layers only.
    """
    with torch.no_grad():
        acts = [x]
        h = x
        for w, b in zip(weights[:-1], biases[:-1], strict=True):
            h = torch.baddbmm(b.unsqueeze(1), h, w.transpose(1, 2)).clamp_(min=0.0)
            acts.append(h)
        out = torch.baddbmm(biases[-1].unsqueeze(1), h, weights[-1].transpose(1, 2))  # (K, B, 1)
        g = (out.squeeze(2) - y).mul_(2.0 / x.shape[1]).unsqueeze(2)  # dL/d(out) per member
        for k in range(len(weights) - 1, -1, -1):
            weights[k].grad = torch.bmm(g.transpose(1, 2), acts[k])
            biases[k].grad = g.sum(1)
            if k > 0:
                g = torch.bmm(g, weights[k]).mul_(acts[k] > 0)


@contextlib.contextmanager
def torch_settings(threads: int, deterministic: bool = True) -> Iterator[None]:
    """Set torch's thread count and deterministic mode for a block, then restore the caller's settings."""
    old_threads = torch.get_num_threads()
    old_det = torch.are_deterministic_algorithms_enabled()
    torch.set_num_threads(max(1, int(threads)))
    _set_deterministic(deterministic)
    try:
        yield
    finally:
        torch.set_num_threads(old_threads)
        _set_deterministic(old_det)


def _set_deterministic(mode: bool) -> None:
    """``torch.use_deterministic_algorithms(mode)`` without its import of ``torch._inductor`` (2 s per process
    in torch 2.13, paid by every Model 1 job of the workflow): the same switch of the ATen kernels; the
    inductor's copy of the flag only matters to ``torch.compile``, which Model 1 does not use."""
    if (
        torch.are_deterministic_algorithms_enabled() == mode
        and not torch.is_deterministic_algorithms_warn_only_enabled()
    ):
        return
    setter = getattr(torch._C, "_set_deterministic_algorithms", None)
    if setter is None:  # a torch without the private switch: the public call
        torch.use_deterministic_algorithms(mode)
    else:
        setter(mode, warn_only=False)


@functools.cache
def adam_kwargs() -> dict[str, Any]:
    """Fused CPU Adam where this torch has it: the same update rule, a quarter of the per-step overhead."""
    try:
        p = nn.Parameter(torch.zeros(1))
        p.grad = torch.zeros(1)
        torch.optim.Adam([p], lr=1e-3, fused=True).step()
    except (RuntimeError, TypeError):
        return {}
    return {"fused": True}


def pack_weights(
    net: Mapping[str, torch.Tensor], snapshots: Mapping[int, Mapping[str, torch.Tensor]]
) -> dict:
    """One flat mapping of tensors: the network's weights as ``net.<name>``, each learning-curve snapshot's
    as ``snapshot.<runs seen>.<name>`` (what a state dict file holds; :func:`unpack_weights` inverts it)."""
    tensors = {f"net.{k}": v.detach().clone() for k, v in net.items()}
    for runs_seen, sd in snapshots.items():
        tensors.update({f"snapshot.{runs_seen}.{k}": v for k, v in sd.items()})
    return tensors


def unpack_weights(tensors: Mapping[str, torch.Tensor]) -> tuple[dict, dict[int, dict]]:
    """The network's weights and the snapshots by runs seen, from :func:`pack_weights`' mapping."""
    main: dict[str, torch.Tensor] = {}
    snaps: dict[int, dict[str, torch.Tensor]] = {}
    for key, value in tensors.items():
        if key.startswith("net."):
            main[key[4:]] = value
        elif key.startswith("snapshot."):
            _, runs_seen, name = key.split(".", 2)
            snaps.setdefault(int(runs_seen), {})[name] = value
    return main, snaps


__all__ = ["MLP", "adam_kwargs", "pack_weights", "stacked_mse_grad_", "torch_settings", "unpack_weights"]
