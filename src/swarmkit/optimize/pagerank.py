"""PageRank of a transition model and the policy fitness F_pr (paper eq. (pagerank)).

``F_pr(π) = (Σ_{s∈S_des} PR_π(s) / |S_des|) / (Σ_{s∈S} PR_π(s) / |S|)``: how much more likely a robot is
to be in a desired local state than in an average one, under the model ``G_π`` of
:mod:`swarmkit.model2.estimator`. Because PageRank sums to 1 this is ``N · mean_{s∈S_des} PR_π(s)``.

PageRank is computed exactly as the original (docs/design.md, "PageRank fitness"): row-normalise ``G`` (zero
rows stay zero), start from the uniform vector, iterate ``π ← π G`` until ``‖Δ‖₂ < tol`` (1e-8) or
``max_iter`` (5000) iterations, then divide by the sum. There is no damping and no teleportation, so mass that
reaches a zero row leaks away and only the final normalisation compensates it. The kernels are compiled with
numba: the optimiser calls them ~10⁴ times per optimisation, and networkx (kept for verification) is ~25x
slower.

States that never occur in the counts ("no information") are left out: PageRank and F_pr are computed over
the observed states only (N in the formula is their number; desired states without information are dropped
and listed in :attr:`FprEvaluator.dropped`).
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numba import njit

from swarmkit.errors import SwarmkitError, check_is_fitted

if TYPE_CHECKING:
    from swarmkit.model2.estimator import TransitionModel

TOL = 1e-8
MAX_ITER = 5000


# ---------------------------------------------------------------------- compiled kernels
@njit(cache=True)
def _power_iteration(G, tol, max_iter, pr, nxt):  # pragma: no cover - compiled
    """Power iteration on a row-normalised ``G`` in place of ``pr``; returns the number of iterations."""
    n = G.shape[0]
    for i in range(n):
        pr[i] = 1.0 / n
    it = 0
    while it < max_iter:
        for j in range(n):
            nxt[j] = 0.0
        for i in range(n):
            p = pr[i]
            if p != 0.0:
                for j in range(n):
                    nxt[j] += p * G[i, j]
        d = 0.0
        for j in range(n):
            diff = nxt[j] - pr[j]
            d += diff * diff
            pr[j] = nxt[j]
        it += 1
        if math.sqrt(d) < tol:
            break
    return it


@njit(cache=True)
def _normalize_row(G, i):  # pragma: no cover - compiled
    """Divide row ``i`` of ``G`` by its sum (a zero row stays zero)."""
    m = G.shape[1]
    s = 0.0
    for j in range(m):
        s += G[i, j]
    if s > 0.0:
        for j in range(m):
            G[i, j] = G[i, j] / s


@njit(cache=True)
def _normalize_rows_inplace(G):  # pragma: no cover - compiled
    for i in range(G.shape[0]):
        _normalize_row(G, i)


@njit(cache=True)
def _pagerank_kernel(G_in, tol, max_iter):  # pragma: no cover - compiled
    G = G_in.copy()
    _normalize_rows_inplace(G)
    n = G.shape[0]
    pr = np.empty(n)
    nxt = np.empty(n)
    it = _power_iteration(G, tol, max_iter, pr, nxt)
    s = pr.sum()
    if s > 0.0:
        pr /= s
    else:
        pr[:] = 0.0
    return pr, it


@njit(cache=True)
def mix_google(P, A, E, alpha, G):  # pragma: no cover - compiled
    """Fill ``G`` (N x N) with the row-normalised ``diag(α) H_π + diag(1 − α) Ê`` of the policy ``P`` (N x M),
    ``H_π = Σ_k diag(π_k) Â_k`` row-normalised when M > 1: the one definition of G used by the GA's fitness
    and by the robots' online optimisation (:mod:`swarmkit.online.nelder_mead`)."""
    n = G.shape[0]
    m = P.shape[1]
    for i in range(n):
        for j in range(n):
            G[i, j] = 0.0
        for k in range(m):
            w = P[i, k]
            if w != 0.0:
                for j in range(n):
                    G[i, j] += w * A[k, i, j]
        if m > 1:
            _normalize_row(G, i)
        a = alpha[i]
        s = 0.0
        for j in range(n):
            g = a * G[i, j] + (1.0 - a) * E[i, j]
            G[i, j] = g
            s += g
        if s > 0.0:
            for j in range(n):
                G[i, j] = G[i, j] / s


@njit(cache=True)
def _fpr_batch(X, n_actions, epsilon, obs, A, E, alpha, des, tol, max_iter):  # pragma: no cover - compiled
    """F_pr of every genome (row of ``X``, length N·M, row-major policy) on the observed sub-model.

    Decoding (see :func:`decode_genome`): one action: ``clip(x, ε, 1)``; several: the row divided by its sum
    (an all-zero row becomes uniform), then mixed with the uniform row so that every entry is ≥ ε.
    ``H_π = Σ_k diag(π_k) Â_k`` (row-normalised when M > 1), ``G = diag(α) H_π + diag(1 − α) Ê``,
    row-normalised again by PageRank, as the original.
    """
    n_pop = X.shape[0]
    n = obs.shape[0]
    m = n_actions
    out = np.empty(n_pop)
    P = np.empty((n, m))
    G = np.empty((n, n))
    pr = np.empty(n)
    nxt = np.empty(n)
    for q in range(n_pop):
        # decode the observed rows of the genome
        for i in range(n):
            base = obs[i] * m
            if m == 1:
                x = X[q, base]
                if x < epsilon:
                    x = epsilon
                if x > 1.0:
                    x = 1.0
                P[i, 0] = x
            else:
                s = 0.0
                for k in range(m):
                    s += X[q, base + k]
                for k in range(m):
                    v = X[q, base + k] / s if s > 0.0 else 1.0 / m
                    P[i, k] = (1.0 - m * epsilon) * v + epsilon
        mix_google(P, A, E, alpha, G)
        _power_iteration(G, tol, max_iter, pr, nxt)
        total = 0.0
        for j in range(n):
            total += pr[j]
        if total > 0.0:
            acc = 0.0
            for d in des:
                acc += pr[d]
            out[q] = n * (acc / des.shape[0]) / total
        else:
            out[q] = 0.0
    return out


# ---------------------------------------------------------------------- public API
def pagerank(G: np.ndarray, tol: float = TOL, max_iter: int = MAX_ITER) -> np.ndarray:
    """PageRank of the (non-negative, square) matrix ``G`` by the original's power iteration.

    Rows of ``G`` are normalised first (all-zero rows stay zero and leak mass); the result sums to 1, or is
    all zeros if every bit of mass leaked (a nilpotent ``G``; the original divided 0 by 0 there).
    """
    g = np.ascontiguousarray(G, dtype=np.float64)
    if g.ndim != 2 or g.shape[0] != g.shape[1] or g.shape[0] == 0:
        raise ValueError(f"PageRank needs a non-empty square matrix, got shape {g.shape}")
    if not np.isfinite(g).all() or (g < 0).any():
        raise ValueError("PageRank needs a finite, non-negative matrix")
    pr, _ = _pagerank_kernel(g, float(tol), int(max_iter))
    return pr


def pagerank_iterations(G: np.ndarray, tol: float = TOL, max_iter: int = MAX_ITER) -> tuple[np.ndarray, int]:
    """:func:`pagerank` and the number of power iterations it took (for diagnostics and benchmarks)."""
    g = np.ascontiguousarray(G, dtype=np.float64)
    if g.ndim != 2 or g.shape[0] != g.shape[1] or g.shape[0] == 0:
        raise ValueError(f"PageRank needs a non-empty square matrix, got shape {g.shape}")
    pr, it = _pagerank_kernel(g, float(tol), int(max_iter))
    return pr, int(it)


def validate_desired(
    desired: Iterable[int] | np.ndarray, n_states: int, *, source: str = "desired"
) -> np.ndarray:
    """Desired states as a sorted array of unique ids; a clear error if empty or out of range.

    Accepts state ids or a boolean mask of length ``n_states``. ``source`` names the file or argument in
    the error message.
    """
    if not isinstance(desired, np.ndarray):
        items = list(desired)
        if items and all(type(x) is int for x in items):  # fast path: plain ids (F_pr is evaluated often)
            ids = sorted(set(items))
            if ids[0] < 0 or ids[-1] >= n_states:
                bad = sorted(x for x in ids if not 0 <= x < n_states)
                raise SwarmkitError(f"{source}: desired state id(s) {bad} out of range 0..{n_states - 1}")
            return np.array(ids, dtype=np.int64)
        arr = np.asarray(items)
    else:
        arr = desired
    if arr.dtype == bool:
        if arr.shape != (n_states,):
            raise SwarmkitError(
                f"{source}: a desired-state mask must have {n_states} entries, got {arr.shape}"
            )
        arr = np.flatnonzero(arr)
    if arr.size == 0:
        raise SwarmkitError(f"{source}: the set of desired states is empty; expected at least one state id")
    if arr.ndim != 1 or not (np.issubdtype(arr.dtype, np.integer) or _all_integral(arr)):
        raise SwarmkitError(
            f"{source}: desired states must be a list of integer state ids, got {arr.tolist()}"
        )
    ids = arr.astype(np.int64)
    bad = ids[(ids < 0) | (ids >= n_states)]
    if bad.size:
        raise SwarmkitError(
            f"{source}: desired state id(s) {sorted(set(bad.tolist()))} out of range 0..{n_states - 1}"
        )
    return np.unique(ids)


def _all_integral(arr: np.ndarray) -> bool:
    try:
        f = arr.astype(np.float64)
    except (TypeError, ValueError):
        return False
    return bool(np.all(np.isfinite(f)) and np.all(f == np.round(f)))


def read_desired(path: str | os.PathLike[str], case: str) -> list[int]:
    """Read the ``case`` and ``desired`` keys of a desired-state file and validate them against ``case``.

    The file is produced by ``swarmkit desired-states`` (a JSON object; other keys are ignored).
    """
    from swarmkit.cases import get_case

    path = Path(path)
    try:
        doc: Any = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise SwarmkitError(f"desired-state file {path} does not exist") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise SwarmkitError(f"desired-state file {path} is not readable JSON ({exc})") from None
    if not isinstance(doc, dict) or "case" not in doc or "desired" not in doc:
        raise SwarmkitError(
            f"desired-state file {path}: expected a JSON object with keys 'case' and 'desired'"
        )
    if doc["case"] != case:
        raise SwarmkitError(f"desired-state file {path} is for case {doc['case']!r}, expected case {case!r}")
    if not isinstance(doc["desired"], list) or not all(
        isinstance(s, int) and not isinstance(s, bool) for s in doc["desired"]
    ):
        raise SwarmkitError(f"desired-state file {path}: key 'desired' must be a list of integer state ids")
    ids = validate_desired(doc["desired"], get_case(case).n_states, source=f"desired-state file {path}")
    return [int(s) for s in ids]


class FprEvaluator:
    """F_pr of policies (or GA genomes) for one model and one desired set, ready to be called many times.

    Attributes:
        desired: observed desired state ids used in F_pr.
        dropped: desired state ids left out because they never occur in the counts.
        epsilon: lower bound applied when decoding genomes (see :func:`decode_genome`).
    """

    def __init__(
        self,
        model: TransitionModel,
        desired: Iterable[int] | np.ndarray,
        *,
        epsilon: float = 0.0,
        tol: float = TOL,
        max_iter: int = MAX_ITER,
    ) -> None:
        check_is_fitted(model)
        self.model = model
        n, m = model.n_states_, model.n_actions_
        ids = validate_desired(desired, n)
        pos = model._pos[ids]
        self.desired = ids[pos >= 0]
        self.dropped = ids[pos < 0]
        if self.desired.size == 0:
            raise SwarmkitError(
                f"none of the desired states {ids.tolist()} occur in the model's counts; F_pr is undefined"
            )
        check_epsilon(epsilon, m)
        self.epsilon = float(epsilon)
        self.tol = float(tol)
        self.max_iter = int(max_iter)
        self._des = np.ascontiguousarray(pos[pos >= 0])
        self._args = (model._obs_idx, model._A_obs, model._E_obs, model._alpha_obs, self._des)
        self._n, self._m = n, m

    def __call__(self, policy: np.ndarray) -> float:
        """F_pr of a policy matrix ``(N, M)`` (no ε applied: the policy is taken as given)."""
        p = self.model.check_policy(policy)
        x = p.reshape(1, -1)
        obs, A, E, alpha, des = self._args
        return float(_fpr_batch(x, self._m, 0.0, obs, A, E, alpha, des, self.tol, self.max_iter)[0])

    def genomes(self, X: np.ndarray) -> np.ndarray:
        """F_pr of each GA genome (rows of ``X``, length N·M), decoded with this evaluator's ε."""
        x = np.ascontiguousarray(X, dtype=np.float64)
        if x.ndim != 2 or x.shape[1] != self._n * self._m:
            raise ValueError(f"genomes must be (n, {self._n * self._m}), got {x.shape}")
        obs, A, E, alpha, des = self._args
        return _fpr_batch(x, self._m, self.epsilon, obs, A, E, alpha, des, self.tol, self.max_iter)

    def decode(self, genome: np.ndarray) -> np.ndarray:
        """The policy matrix a genome stands for (what :meth:`genomes` evaluates)."""
        return decode_genome(genome, self._n, self._m, self.epsilon)


def check_epsilon(epsilon: float, n_actions: int) -> None:
    """ε must allow a policy: 0 ≤ ε ≤ 1 (one action) or ≤ 1/M (M actions, rows sum to 1)."""
    hi = 1.0 if n_actions == 1 else 1.0 / n_actions
    if not (np.isfinite(epsilon) and 0.0 <= epsilon <= hi):
        raise SwarmkitError(f"epsilon {epsilon} is out of range; expected 0 <= epsilon <= {hi:g}")


def decode_genome(genome: np.ndarray, n_states: int, n_actions: int, epsilon: float = 0.0) -> np.ndarray:
    """Genome (flat, row-major, genes in [0, 1]) → policy matrix, as the GA's fitness sees it.

    One action (bernoulli): ``clip(x, ε, 1)`` (the paper's Remark: every entry ≥ ε). Several actions
    (categorical): the row divided by its sum (the original's ``reshape_policy``; an all-zero row, which the
    original left empty, becomes uniform so that every genome is a valid policy), then
    ``(1 − Mε)·row + ε`` so that every entry is ≥ ε and the row still sums to 1.
    """
    x = np.asarray(genome, dtype=np.float64).reshape(n_states, n_actions)
    if n_actions == 1:
        return np.clip(x, epsilon, 1.0)
    s = x.sum(axis=1, keepdims=True)
    rows = np.where(s > 0, x / np.where(s > 0, s, 1.0), 1.0 / n_actions)
    return (1.0 - n_actions * epsilon) * rows + epsilon


def fpr(policy: np.ndarray, model: TransitionModel, desired: Iterable[int] | np.ndarray) -> float:
    """F_pr of ``policy`` under ``model`` for the desired states (paper eq. (pagerank)).

    ``N · Σ_{s∈des} PR_s / |des|`` over the observed states. An empty desired set is a SwarmkitError.
    The prepared :class:`FprEvaluator` is kept on the model per desired list of plain ints (refitting the
    model clears it), so repeated calls cost one kernel call; for GA genomes use :class:`FprEvaluator`.
    """
    key = None
    if isinstance(desired, list | tuple | range):
        items = tuple(desired)
        if all(type(x) is int for x in items):
            key = items
    cache = model.__dict__.setdefault("_fpr_cache", {})
    ev = cache.get(key) if key is not None else None
    if ev is None:
        ev = FprEvaluator(model, desired)
        if key is not None:
            if len(cache) >= 32:  # a handful of desired sets per model in practice; keep it bounded
                cache.clear()
            cache[key] = ev
    return ev(policy)


def model_pagerank(model: TransitionModel, matrix: np.ndarray) -> np.ndarray:
    """PageRank of an (N, N) matrix of ``model`` over its observed states; 0 for states without data."""
    obs = model._obs_idx
    out = np.zeros(model.n_states_)
    out[obs] = pagerank(np.asarray(matrix)[np.ix_(obs, obs)])
    return out
