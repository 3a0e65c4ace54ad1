"""F_pr as an average-reward Markov decision process, and its exact maximum by policy iteration.

Why this works (docs/optimisation.md has the long form). PageRank here has no damping and no teleportation
(paper eq. (pagerank), computed as the original did): it is the limit of ``u G_π^t`` from the uniform vector
``u`` over the observed states, normalised. When every row of ``G_π`` is a probability row, that limit is
``u P*`` with ``P*`` the (Cesàro) limiting matrix of the chain, so

    F_pr(π) = N · mean_{d∈D} PR(d) = (1/|D|) Σ_s g_π(s),

where ``g_π(s)`` is the long-run share of decisions spent in the desired set D from start ``s``: the *gain*
of the chain with reward ``r(s) = 1[s ∈ D]``. Maximising F_pr is therefore the average-reward control of a
Markov chain whose action in state ``s`` picks the row ``G_π(s, ·)``.

Each row of ``G_π`` depends only on the policy's row in the same state, through a linear-fractional map
(mix the action rows ``Â_k(s, ·)`` with the policy's weights, normalise, mix with ``Ê(s, ·)`` by ``α_s``,
normalise). Such a map sends the policy's simplex (or, with the bound ε, the shrunken simplex; for one
action the segment [ε, 1]) onto the convex hull of the images of its vertices. A finite MDP attains its
optimal gain with a deterministic stationary policy, so it is enough to let each state choose one vertex:
one action (categorical cases) or "act"/"do not act" (bernoulli cases). Multichain policy iteration
(Puterman 1994, §9.2) then returns a policy whose gain is maximal from *every* start state at once, hence
maximal in their sum — the exact maximum of F_pr.

When it is not exact (each is reported in :attr:`ExactResult.caveats`):

* a candidate row that is all zero (one action, ``α_s = 1`` and ``π_s = 0``: the robot never acts and no
  environment transition is known; or a state observed only as a destination). PageRank then *leaks* mass
  and is no longer a stationary distribution; such a candidate is left out (a state with no other candidate
  keeps a self-loop in the MDP, and the result says so). The GA may score a leaking policy differently;
* a periodic chain, where the power iteration does not converge and stops after ``max_iter`` steps at some
  phase, while the MDP uses the Cesàro average. With α < 1 and M = 1 nothing else changes: the two vertices
  π_s ∈ {ε, 1} give the rows ``Ê(s)`` (or ``ε``'s mixture) and ``α_s Â(s) + (1 − α_s) Ê(s)``, and every
  π_s in between gives a point of the segment between them.

Pinned rows (blind-spot states, :mod:`swarmkit.optimize.blindspots`) have one candidate only: the pinned row.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

import numpy as np

from swarmkit.errors import check_is_fitted
from swarmkit.model2.estimator import TransitionModel, mean_random_policy
from swarmkit.optimize.pagerank import FprEvaluator, check_epsilon, validate_desired

#: Entries of P below this are treated as absent edges when finding the chain's classes.
EDGE_TOL = 1e-14
#: Improvements smaller than this are ties (the current action is kept: guarantees termination).
IMPROVE_TOL = 1e-11
MAX_ITER = 1000


@dataclass
class ExactResult:
    """Outcome of :func:`optimize_exact`.

    Attributes:
        policy: (N, M) the optimal policy (vertex rows; pinned rows as given; unobserved rows = the training
            policy, as the GA leaves them).
        fitness: F_pr of ``policy`` by the PageRank power iteration (what the GA's fitness measures).
        fitness_mdp: (1/|D|) Σ_s gain(s) from the MDP; equals ``fitness`` up to the power iteration's
            tolerance when the result is exact.
        gain: (N,) long-run share of time in D from each state (NaN for unobserved states).
        iterations: policy-iteration rounds.
        caveats: reasons the result may not be the exact maximum of F_pr (empty: exact).
        leak_candidates: states where a candidate row was all zero (the robot would never act and nothing
            else is known) and was left out: the result is the maximum over policies without such leaks.
    """

    policy: np.ndarray
    fitness: float
    fitness_mdp: float
    gain: np.ndarray
    iterations: int
    caveats: list[str] = field(default_factory=list)
    leak_candidates: list[int] = field(default_factory=list)

    @property
    def exact(self) -> bool:
        return not self.caveats


def _g_row(policy_row: np.ndarray, A: np.ndarray, E: np.ndarray, alpha: float, epsilon: float) -> np.ndarray:
    """The row of G for one state and one policy row, computed as :func:`pagerank._fpr_batch` does."""
    m = A.shape[0]
    if m == 1:
        p = np.clip(policy_row, epsilon, 1.0)
        h = p[0] * A[0]
    else:
        s = policy_row.sum()
        v = policy_row / s if s > 0 else np.full(m, 1.0 / m)
        p = (1.0 - m * epsilon) * v + epsilon
        h = p @ A
        hs = h.sum()
        if hs > 0:
            h = h / hs
    g = alpha * h + (1.0 - alpha) * E
    gs = g.sum()
    return g / gs if gs > 0 else g


def vertex_rows(n_actions: int) -> np.ndarray:
    """The policy rows each state chooses among: one-hot rows (M > 1) or {0, 1} (M = 1), before ε."""
    if n_actions == 1:
        return np.array([[0.0], [1.0]])
    return np.eye(n_actions)


def limiting_matrix(P: np.ndarray) -> np.ndarray:
    """Cesàro limit ``P* = lim (1/T) Σ_t P^t`` of a row-stochastic matrix (any class structure).

    Recurrent classes are the closed communicating classes of the graph of ``P``; each gets its stationary
    distribution, and a transient state splits its mass over the classes by its absorption probabilities.
    """
    n = P.shape[0]
    reach = (P > EDGE_TOL) | np.eye(n, dtype=bool)
    while True:  # transitive closure by repeated squaring (n <= a few dozen)
        nxt = (reach.astype(np.int64) @ reach.astype(np.int64)) > 0
        if (nxt == reach).all():
            break
        reach = nxt
    recurrent = ~(reach & ~reach.T).any(axis=1)  # s reaches nothing that cannot reach s back
    star = np.zeros_like(P)
    classes: list[np.ndarray] = []
    seen = np.zeros(n, dtype=bool)
    for s in np.flatnonzero(recurrent):
        if seen[s]:
            continue
        members = np.flatnonzero(reach[s] & reach[:, s])
        seen[members] = True
        classes.append(members)
        sub = P[np.ix_(members, members)]
        k = members.size
        lhs = sub.T - np.eye(k)
        lhs[-1] = 1.0
        rhs = np.zeros(k)
        rhs[-1] = 1.0
        mu = np.linalg.solve(lhs, rhs)
        star[np.ix_(members, members)] = mu[None, :]
    transient = np.flatnonzero(~recurrent)
    if transient.size:
        q = P[np.ix_(transient, transient)]
        into = np.stack([P[np.ix_(transient, c)].sum(axis=1) for c in classes], axis=1)
        # I − Q with its diagonal as the mass that leaves each state (Σ_{j≠i} P_ij), not 1 − P_ii: a state
        # that stays with probability 1 − 1e-14 would otherwise lose every digit to cancellation
        k = np.arange(transient.size)
        leave = P[transient].copy()
        leave[k, transient] = 0.0
        m = -q
        m[k, k] = leave.sum(axis=1)
        absorb = np.linalg.solve(m, into)
        for j, c in enumerate(classes):
            mu = star[c[0], c]
            star[np.ix_(transient, c)] = absorb[:, j : j + 1] * mu[None, :]
    return star


def evaluate_chain(P: np.ndarray, reward: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Gain ``g = P* r`` and bias ``h = (I − P + P*)⁻¹ (I − P*) r`` of a Markov reward chain."""
    star = limiting_matrix(P)
    n = P.shape[0]
    gain = star @ reward
    bias = np.linalg.solve(np.eye(n) - P + star, reward - gain)
    return gain, bias


def policy_iteration(
    rows: list[np.ndarray], reward: np.ndarray, start: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, int]:
    """Multichain average-reward policy iteration (Puterman §9.2).

    ``rows[s]`` is a (k_s, n) array of the transition rows state ``s`` can choose; returns the chosen index
    per state, the gain, and the number of rounds. Ties keep the current choice, which guarantees
    termination; the first improving candidate (lowest index) wins, so the result is deterministic.
    """
    n = len(rows)
    choice = np.zeros(n, dtype=np.int64) if start is None else np.asarray(start, dtype=np.int64).copy()
    for it in range(1, MAX_ITER + 1):
        P = np.stack([rows[s][choice[s]] for s in range(n)])
        gain, bias = evaluate_chain(P, reward)
        changed = False
        for s in range(n):  # first: improve the gain
            q = rows[s] @ gain
            best = int(np.argmax(q))
            if q[best] > q[choice[s]] + IMPROVE_TOL:
                choice[s] = best
                changed = True
        if changed:
            continue
        for s in range(n):  # then, among gain-optimal candidates, improve the bias
            q = rows[s] @ gain
            ok = q >= q.max() - IMPROVE_TOL
            v = np.where(ok, reward[s] + rows[s] @ bias, -np.inf)
            best = int(np.argmax(v))
            if v[best] > v[choice[s]] + IMPROVE_TOL:
                choice[s] = best
                changed = True
        if not changed:
            return choice, gain, it
    raise RuntimeError(f"policy iteration did not converge in {MAX_ITER} rounds")  # pragma: no cover


def optimize_exact(
    model: TransitionModel,
    desired: Iterable[int] | np.ndarray,
    *,
    epsilon: float = 0.0,
    pinned: Mapping[int, np.ndarray] | None = None,
) -> ExactResult:
    """The policy that maximises F_pr exactly (see the module docstring for when "exactly" holds).

    ``pinned`` maps state ids to fixed policy rows (kept as given, in the MDP and in the result).
    """
    check_is_fitted(model)
    check_epsilon(epsilon, model.n_actions_)
    n, m = model.n_states_, model.n_actions_
    ids = validate_desired(desired, n)
    ev = FprEvaluator(model, ids, epsilon=epsilon)  # raises if no desired state is observed
    pinned = {int(s): np.asarray(r, dtype=np.float64).reshape(m) for s, r in (pinned or {}).items()}
    obs = model._obs_idx
    A, E, alpha = model._A_obs, model._E_obs, model._alpha_obs
    vertices = vertex_rows(m)
    caveats: list[str] = []
    leaks: list[int] = []  # states where a candidate with an all-zero row was left out
    candidates: list[np.ndarray] = []  # policy rows per observed state
    rows: list[np.ndarray] = []  # their G rows
    for i, s in enumerate(obs):
        pol = pinned[s][None, :] if s in pinned else vertices
        g = np.stack([_g_row(p, A[:, i], E[i], alpha[i], epsilon) for p in pol])
        keep = g.sum(axis=1) > 0
        if not keep.any():
            caveats.append(f"state {s} has no outgoing transition under any policy (PageRank leaks there)")
            g = np.zeros((1, obs.size))
            g[0, i] = 1.0  # a self-loop stands in for the leak
            keep = np.array([True])
            pol = pol[:1]
        elif not keep.all():
            leaks.append(int(s))
        candidates.append(pol[keep])
        rows.append(g[keep])
    reward = np.zeros(obs.size)
    reward[model._pos[ev.desired]] = 1.0
    choice, gain, iterations = policy_iteration(rows, reward)
    policy = mean_random_policy(n, m)
    if epsilon > 0:
        policy = np.clip(policy, epsilon, 1.0)
    for i, s in enumerate(obs):
        row = candidates[i][choice[i]]
        if m == 1:
            row = np.clip(row, epsilon, 1.0)
        elif s not in pinned:
            row = (1.0 - m * epsilon) * row + epsilon
        policy[s] = row
    P = np.stack([rows[i][choice[i]] for i in range(obs.size)])
    fitness_mdp = float(gain.sum() / ev.desired.size)
    fitness = ev(policy)
    if _is_periodic(P):
        caveats.append("the optimal chain is periodic: the power iteration stops at a phase, not the average")
    full_gain = np.full(n, np.nan)
    full_gain[obs] = gain
    return ExactResult(
        policy=policy,
        fitness=fitness,
        fitness_mdp=fitness_mdp,
        gain=full_gain,
        iterations=iterations,
        caveats=caveats,
        leak_candidates=leaks,
    )


def _is_periodic(P: np.ndarray) -> bool:
    """True if some recurrent class of ``P`` has period > 1.

    The period of a class is the gcd of ``level(u) + 1 − level(v)`` over its edges ``u → v``, with levels
    from a breadth-first search inside the class.
    """
    import math

    star = limiting_matrix(P)
    adj = P > EDGE_TOL
    todo = set(np.flatnonzero(np.diag(star) > 0).tolist())
    while todo:
        root = todo.pop()
        members = set(np.flatnonzero(star[root] > 0).tolist())
        todo -= members
        level = {root: 0}
        frontier = [root]
        period = 0
        while frontier:
            nxt = []
            for u in frontier:
                for v in np.flatnonzero(adj[u]).tolist():
                    if v not in members:
                        continue
                    if v not in level:
                        level[v] = level[u] + 1
                        nxt.append(v)
                    else:
                        period = math.gcd(period, level[u] + 1 - level[v])
            frontier = nxt
        if period > 1:
            return True
    return False
