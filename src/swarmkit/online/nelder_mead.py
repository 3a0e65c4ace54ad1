"""The online robots' optimisation, compiled: maximise F_pr of the robot's own Model 2 over its policy with a
few Nelder-Mead iterations warm-started from the policy it has, for every robot of every run at once.

Why not ``scipy.optimize.minimize`` in a Python loop: the experiment runs ~3 x 10^4 optimisations per case
and variant (30 robots x 10 runs x one per decision period), and case B1's has up to 128 variables, so
one call needs ~150 F_pr evaluations. Through scipy each evaluation is a Python call plus scipy's own
per-iteration overhead; the benchmark (``benchmarks/bench_online.py --scipy``) measures the difference. The
algorithm here is scipy's ``_minimize_neldermead`` with ``adaptive=True`` and no bounds, statement for
statement (same initial simplex, coefficients, order of operations, stopping test), and
``tests/test_online.py`` checks that it returns what scipy returns. Both are also what the original's
OptimLib Nelder-Mead did (docs/online.md): initial simplex ``x0 + 0.05 x0[i] e_i`` (``0.00025 e_i`` where
``x0[i] = 0``), adaptive coefficients for dimension n (reflection 1, expansion 1 + 2/n, contraction
0.75 - 1/(2n), shrink 1 - 1/n), the best vertex returned whether or not it converged.

The objective is ``-F_pr`` of the decoded policy under the Model 2 that the robot's counts give
(:mod:`swarmkit.model2.estimator`, :mod:`swarmkit.optimize.pagerank`: the same estimator, restriction to the
observed states and power iteration as offline). Decoding keeps every trial point in the policy space, so the
optimiser may step outside it but is only ever scored, and only ever returns, a valid policy: one action (case
A): ``clip(x, 0, 1)``; several (case B1): ``max(x, 0)`` divided by the row sum (a row that clips to all zeros
becomes uniform). Only the rows of observed states are variables (the rest carry no information, as in
:mod:`swarmkit.optimize.optimizer`); they keep their values.

Determinism: each (run, robot) task is independent and writes only its own output, so ``prange`` over tasks
gives the same result for any number of threads; vertex ties are broken by a stable sort.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numba as nb
import numpy as np

from swarmkit.errors import SwarmkitError
from swarmkit.optimize.pagerank import MAX_ITER, TOL, _power_iteration, mix_google

#: Outcome codes of one task (``status`` of :func:`optimise_all`).
KEPT_EMPTY = 0  # no action transition counted yet: the policy has no effect on the model; kept
KEPT_NO_DESIRED = 1  # no desired state observed yet: F_pr is undefined; kept
OPTIMISED = 2

_JIT = {"cache": True, "error_model": "numpy"}


@nb.njit(**_JIT)
def _decode(x, n, m, P):
    """Trial point ``x`` (n*m, row-major) -> policy rows ``P`` (n, m) in the policy space."""
    for i in range(n):
        if m == 1:
            v = x[i]
            P[i, 0] = 0.0 if v < 0.0 else (1.0 if v > 1.0 else v)
        else:
            s = 0.0
            for k in range(m):
                v = x[i * m + k]
                if v > 0.0:
                    s += v
            for k in range(m):
                v = x[i * m + k]
                P[i, k] = (v if v > 0.0 else 0.0) / s if s > 0.0 else 1.0 / m


@nb.njit(**_JIT)
def _neg_fpr(x, n, m, A, E, alpha, des, P, G, pr, nxt, tol, max_iter):
    """-F_pr of the decoded ``x`` on the observed sub-model (as
    :func:`swarmkit.optimize.pagerank._fpr_batch`)."""
    _decode(x, n, m, P)
    mix_google(P, A, E, alpha, G)
    _power_iteration(G, tol, max_iter, pr, nxt)
    total = 0.0
    for j in range(n):
        total += pr[j]
    if total <= 0.0:
        return 0.0
    acc = 0.0
    for d in des:
        acc += pr[d]
    return -(n * (acc / des.shape[0]) / total)


@nb.njit(**_JIT)
def _sort_simplex(sim, fsim, tmp_row):
    """Order the vertices by value, stably (insertion sort; ties keep their order, like numpy's argsort on
    the <= 17 vertices of case A, and deterministically beyond)."""
    n1 = fsim.shape[0]
    for p in range(1, n1):
        fv = fsim[p]
        tmp_row[:] = sim[p]
        q = p - 1
        while q >= 0 and fsim[q] > fv:
            fsim[q + 1] = fsim[q]
            sim[q + 1] = sim[q]
            q -= 1
        fsim[q + 1] = fv
        sim[q + 1] = tmp_row


@nb.njit(**_JIT)
def _model(counts, desired, obs_pos):
    """Model 2 of one count array (M + 1, N, N) restricted to the observed states (as TransitionModel).

    Returns (obs, A_obs, E_obs, alpha_obs, des_pos, n_action_counts); ``obs_pos`` (N,) receives each
    state's position among the observed ones (-1: unobserved).
    """
    m = counts.shape[0] - 1
    ns = counts.shape[1]
    occurs = np.zeros(ns, np.bool_)
    h_total = 0
    for k in range(m + 1):
        for i in range(ns):
            for j in range(ns):
                c = counts[k, i, j]
                if c != 0:
                    occurs[i] = True
                    occurs[j] = True
                    if k < m:
                        h_total += c
    n = 0
    for s in range(ns):
        obs_pos[s] = -1
        if occurs[s]:
            obs_pos[s] = n
            n += 1
    obs = np.empty(n, np.int64)
    for s in range(ns):
        if obs_pos[s] >= 0:
            obs[obs_pos[s]] = s
    A = np.zeros((m, n, n))
    E = np.zeros((n, n))
    alpha = np.zeros(n)
    for i in range(n):
        si = obs[i]
        h = 0.0
        for k in range(m):
            rs = 0.0
            for j in range(ns):
                rs += counts[k, si, j]
            h += rs
            if rs > 0.0:
                for j in range(n):
                    A[k, i, j] = counts[k, si, obs[j]] / rs
        e = 0.0
        for j in range(ns):
            e += counts[m, si, j]
        if e > 0.0:
            for j in range(n):
                E[i, j] = counts[m, si, obs[j]] / e
        if h + e > 0.0:
            alpha[i] = h / (h + e)
    nd = 0
    for s in desired:
        if obs_pos[s] >= 0:
            nd += 1
    des = np.empty(nd, np.int64)
    q = 0
    for s in desired:
        if obs_pos[s] >= 0:
            des[q] = obs_pos[s]
            q += 1
    return obs, A, E, alpha, des, h_total


@nb.njit(**_JIT)
def nelder_mead(x0, n, m, A, E, alpha, des, iterations, xatol, fatol, tol, max_iter):
    """Minimise -F_pr from ``x0`` with ``iterations`` Nelder-Mead iterations (scipy's algorithm, adaptive
    coefficients; scipy's ``maxiter`` = ``iterations + 1``, since it counts the initial simplex as one).

    Returns (best vertex, its value, value of x0, number of evaluations).
    """
    N = x0.shape[0]
    dim = float(N)
    rho = 1.0
    chi = 1.0 + 2.0 / dim
    psi = 0.75 - 1.0 / (2.0 * dim)
    sigma = 1.0 - 1.0 / dim
    P = np.empty((n, m))
    G = np.empty((n, n))
    pr = np.empty(n)
    nxt = np.empty(n)
    sim = np.empty((N + 1, N))
    fsim = np.empty(N + 1)
    tmp = np.empty(N)
    xbar = np.empty(N)
    xr = np.empty(N)
    xe = np.empty(N)
    sim[0] = x0
    for k in range(N):
        sim[k + 1] = x0
        if x0[k] != 0.0:
            sim[k + 1, k] = (1.0 + 0.05) * x0[k]
        else:
            sim[k + 1, k] = 0.00025
    for k in range(N + 1):
        fsim[k] = _neg_fpr(sim[k], n, m, A, E, alpha, des, P, G, pr, nxt, tol, max_iter)
    f0 = fsim[0]
    nfev = N + 1
    _sort_simplex(sim, fsim, tmp)
    for _ in range(iterations):
        dx = 0.0
        for j in range(1, N + 1):
            for k in range(N):
                d = abs(sim[j, k] - sim[0, k])
                if d > dx:
                    dx = d
        df = 0.0
        for j in range(1, N + 1):
            d = abs(fsim[0] - fsim[j])
            if d > df:
                df = d
        if dx <= xatol and df <= fatol:
            break
        for k in range(N):
            xbar[k] = 0.0
        for j in range(N):
            for k in range(N):
                xbar[k] += sim[j, k]
        for k in range(N):
            xbar[k] = xbar[k] / N
            xr[k] = (1.0 + rho) * xbar[k] - rho * sim[N, k]
        fxr = _neg_fpr(xr, n, m, A, E, alpha, des, P, G, pr, nxt, tol, max_iter)
        nfev += 1
        doshrink = False
        if fxr < fsim[0]:
            for k in range(N):
                xe[k] = (1.0 + rho * chi) * xbar[k] - rho * chi * sim[N, k]
            fxe = _neg_fpr(xe, n, m, A, E, alpha, des, P, G, pr, nxt, tol, max_iter)
            nfev += 1
            if fxe < fxr:
                sim[N] = xe
                fsim[N] = fxe
            else:
                sim[N] = xr
                fsim[N] = fxr
        elif fxr < fsim[N - 1]:
            sim[N] = xr
            fsim[N] = fxr
        else:
            if fxr < fsim[N]:  # outside contraction
                for k in range(N):
                    xe[k] = (1.0 + psi * rho) * xbar[k] - psi * rho * sim[N, k]
                fxc = _neg_fpr(xe, n, m, A, E, alpha, des, P, G, pr, nxt, tol, max_iter)
                nfev += 1
                if fxc <= fxr:
                    sim[N] = xe
                    fsim[N] = fxc
                else:
                    doshrink = True
            else:  # inside contraction
                for k in range(N):
                    xe[k] = (1.0 - psi) * xbar[k] + psi * sim[N, k]
                fxcc = _neg_fpr(xe, n, m, A, E, alpha, des, P, G, pr, nxt, tol, max_iter)
                nfev += 1
                if fxcc < fsim[N]:
                    sim[N] = xe
                    fsim[N] = fxcc
                else:
                    doshrink = True
            if doshrink:
                for j in range(1, N + 1):
                    for k in range(N):
                        sim[j, k] = sim[0, k] + sigma * (sim[j, k] - sim[0, k])
                    fsim[j] = _neg_fpr(sim[j], n, m, A, E, alpha, des, P, G, pr, nxt, tol, max_iter)
                    nfev += 1
        _sort_simplex(sim, fsim, tmp)
    return sim[0].copy(), fsim[0], f0, nfev


@nb.njit(**_JIT)
def optimise_one(counts, policy, desired, iterations, xatol, fatol, tol, max_iter, out):
    """One robot: its Model 2 from ``counts`` (M + 1, N, N), its policy (N, M) optimised into ``out``.

    Returns (status, F_pr before, F_pr after, evaluations); F_pr is NaN where the policy was kept.
    """
    ns = policy.shape[0]
    m = policy.shape[1]
    out[:, :] = policy
    obs_pos = np.empty(ns, np.int64)
    obs, A, E, alpha, des, h_total = _model(counts, desired, obs_pos)
    if h_total == 0:
        return KEPT_EMPTY, math.nan, math.nan, 0
    if des.shape[0] == 0:
        return KEPT_NO_DESIRED, math.nan, math.nan, 0
    n = obs.shape[0]
    x0 = np.empty(n * m)
    for i in range(n):
        for k in range(m):
            x0[i * m + k] = policy[obs[i], k]
    best, fbest, f0, nfev = nelder_mead(x0, n, m, A, E, alpha, des, iterations, xatol, fatol, tol, max_iter)
    P = np.empty((n, m))
    _decode(best, n, m, P)
    for i in range(n):
        for k in range(m):
            out[obs[i], k] = P[i, k]
    return OPTIMISED, -f0, -fbest, nfev


@nb.njit(parallel=True, **_JIT)
def optimise_all(counts, model_of, policies, desired, iterations, xatol, fatol, tol, max_iter, out, info):
    """Every task at once: task t optimises ``policies[t]`` on ``counts[model_of[t]]`` into ``out[t]``.

    ``info[t]`` = (status, F_pr before, F_pr after, evaluations). Tasks are independent (prange).
    """
    for t in nb.prange(policies.shape[0]):
        st, fb, fa, ne = optimise_one(
            counts[model_of[t]], policies[t], desired, iterations, xatol, fatol, tol, max_iter, out[t]
        )
        info[t, 0] = st
        info[t, 1] = fb
        info[t, 2] = fa
        info[t, 3] = ne


def optimise_policies(
    counts: np.ndarray,
    model_of: np.ndarray,
    policies: np.ndarray,
    desired: np.ndarray,
    *,
    iterations: int,
    xatol: float,
    fatol: float,
    tol: float = TOL,
    max_iter: int = MAX_ITER,
) -> tuple[np.ndarray, np.ndarray]:
    """Optimise ``policies`` (T, N, M), task t on the model of ``counts[model_of[t]]`` ((K, M + 1, N, N)).

    Returns (new policies (T, N, M), info (T, 4): status, F_pr before, F_pr after, evaluations).
    """
    c = np.ascontiguousarray(counts, dtype=np.float64)
    p = np.ascontiguousarray(policies, dtype=np.float64)
    idx = np.ascontiguousarray(model_of, dtype=np.int64)
    des = np.ascontiguousarray(desired, dtype=np.int64)
    out = np.empty_like(p)
    info = np.zeros((p.shape[0], 4))
    optimise_all(
        c, idx, p, des, int(iterations), float(xatol), float(fatol), float(tol), int(max_iter), out, info
    )
    return out, info


@dataclass(frozen=True)
class NelderMeadOnline:
    """The paper's method (``online.method: nelder-mead``): ``iterations`` Nelder-Mead iterations per round,
    warm-started from each robot's policy, stopped early when the simplex is within ``xatol`` / ``fatol``."""

    method: ClassVar[str] = "nelder-mead"
    iterations: int
    xatol: float
    fatol: float

    def __post_init__(self) -> None:
        if self.iterations < 1:
            raise SwarmkitError(f"online: nelder_mead.iterations={self.iterations} must be >= 1")

    def optimise(
        self,
        counts: np.ndarray,
        model_of: np.ndarray,
        policies: np.ndarray,
        desired: np.ndarray,
        *,
        start: np.ndarray,
        seed: np.random.SeedSequence,
        round_index: int,
    ) -> tuple[np.ndarray, np.ndarray]:
        """As :meth:`swarmkit.online.exact.ExactOnline.optimise` (``start``, ``seed`` and ``round_index`` are
        unused: the method is deterministic and keeps no row fixed): info (T, 5) is
        :func:`optimise_policies`'s (status, F_pr before and after, evaluations) and 0 pinned rows."""
        new, info = optimise_policies(
            counts,
            model_of,
            policies,
            desired,
            iterations=self.iterations,
            xatol=self.xatol,
            fatol=self.fatol,
        )
        return new, np.column_stack([info, np.zeros(info.shape[0])])
