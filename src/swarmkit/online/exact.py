"""The online robots' optimisation by the exact maximum of F_pr (``online.method: exact``).

Why. The paper's robots run a few Nelder-Mead iterations per decision period (:mod:`.nelder_mead`). In case
B1 (up to 128 variables) ten iterations barely move the policy from uniform (docs/online.md), so the swarm
cannot learn in 200 s however good its model gets. Offline, the same F_pr is maximised exactly by policy
iteration (:mod:`swarmkit.optimize.mdp`); this module gives every robot (``local``) or every run
(``shared``) that optimiser, on the model its counts give so far. Three rules make the exact maximum usable
on a model that is still filling (docs/online.md, "The exact method", measured there):

1. **Shrinkage of thinly sampled actions** (``prior``, categorical cases). An exact optimiser picks one
   action per state, so an action whose few samples happen to look good or bad decides the policy, and an
   action that is never picked gets no new data. Each action row is therefore estimated with ``prior``
   pseudo-decisions distributed as the state's pooled row (all actions together): an action tried a few
   times is taken to do what the average action does until its own counts say otherwise (the posterior mean
   under a Dirichlet prior centred on the pooled row).
2. **No static state outside S_des** (``active_outside_desired``, one-action cases). Proposition 1: a robot
   that never acts in a state outside S_des can deadlock there, and the paper's remedy is to adapt the
   policy ("During policy optimization, if a deadlock is caused by a new policy ... the policy of the
   robots may be adapted to resolve this"). Online it matters more than offline: the environment row of a
   waiting robot was counted while the others moved, so a noisy early model can make "wait when alone"
   look good, after which no robot moves and the model never learns otherwise. With this rule the
   optimiser's choice in an undesired observed state is "act" (the only vertex that is not static).
3. **Blind spots** (``blind_spots``, categorical cases), as offline (:mod:`swarmkit.optimize.blindspots`): a
   state where the model has evidence that the action does not change the next local state keeps the
   starting policy's row. The statistic is the offline one, the largest total-variation distance of an
   action row from the pooled row, judged by its bootstrap upper bound. Offline the bootstrap resamples
   training runs; a robot online has one run, its own, so the units resampled here are the counted
   transitions (a multinomial resample of the count tensor). A state whose point estimate is already at or
   above ``delta`` is not pinned (nor resampled); a rarely seen state has a wide bound and is not pinned.

Determinism: the bootstrap of task ``t`` at round ``r`` draws from ``SeedSequence(entropy, spawn_key=(..., r,
t))`` of the experiment's seed, so results do not depend on threads or on the order of tasks.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from swarmkit.errors import SwarmkitError
from swarmkit.model2.estimator import TransitionModel
from swarmkit.online.nelder_mead import KEPT_EMPTY, KEPT_NO_DESIRED, OPTIMISED
from swarmkit.optimize.blindspots import effect_size
from swarmkit.optimize.mdp import optimize_exact
from swarmkit.optimize.pagerank import FprEvaluator


def transition_upper_bound(
    actions: np.ndarray,
    rng: np.random.Generator,
    *,
    n_boot: int,
    quantile: float,
    states: np.ndarray | None = None,
) -> np.ndarray:
    """Bootstrap upper bound of ``D_s`` (per state) from one model's action counts ``(M, N, N)``.

    The units are the counted transitions: each resample draws as many transitions as were counted, from
    their empirical distribution over (action, from, to) cells. NaN where fewer than two actions were seen
    (in the data or in every resample), and for the states not in ``states`` (default: all), whose statistic
    is not computed (the resample is of the whole tensor all the same, so a state's bound does not depend on
    which others are asked for).
    """
    c = np.asarray(actions, dtype=np.float64)
    n = c.shape[-1]
    which = np.arange(n) if states is None else np.asarray(states, dtype=np.int64)
    upper = np.full(n, np.nan)
    total = c.sum()
    if total <= 0 or which.size == 0:
        return upper
    point = effect_size(c[:, which])
    flat = c.reshape(-1)
    nz = np.flatnonzero(flat)
    draws = rng.multinomial(int(round(total)), flat[nz] / total, size=n_boot).astype(np.float64)
    boot = np.zeros((n_boot, flat.size))
    boot[:, nz] = draws
    d = effect_size(boot.reshape((n_boot,) + c.shape)[:, :, which])
    some = np.isfinite(d).any(axis=0) & np.isfinite(point)
    upper[which[some]] = np.nanquantile(d[:, some], quantile, axis=0)
    return upper


def shrink_actions(counts: np.ndarray, prior: float) -> np.ndarray:
    """Counts ``(M + 1, N, N)`` with ``prior`` pseudo-decisions of each state's pooled action row added to
    every action row (the environment row, last, is unchanged)."""
    c = np.array(counts, dtype=np.float64)
    if prior <= 0:
        return c
    act = c[:-1]
    total = act.sum(axis=(0, 2))
    pooled = np.divide(act.sum(axis=0), total[:, None], out=np.zeros(act.shape[1:]), where=total[:, None] > 0)
    c[:-1] = act + prior * pooled[None]
    return c


@dataclass(frozen=True)
class ExactOnline:
    """The exact method's settings (rules 1-3 of the module docstring); see :meth:`optimise`."""

    method: ClassVar[str] = "exact"
    prior: float
    active_outside_desired: bool
    blind_spots: bool
    delta: float
    n_boot: int
    quantile: float

    def __post_init__(self) -> None:
        if not (np.isfinite(self.prior) and self.prior >= 0):
            raise SwarmkitError(f"online: exact.prior={self.prior} must be a number >= 0")
        if not 0.0 <= self.delta <= 1.0:
            raise SwarmkitError(f"online: blind_spots.delta={self.delta} must be in [0, 1]")
        if self.n_boot < 1:
            raise SwarmkitError(f"online: blind_spots.n_boot={self.n_boot} must be >= 1")
        if not 0.0 < self.quantile < 1.0:
            raise SwarmkitError(f"online: blind_spots.quantile={self.quantile} must be in (0, 1)")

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
        """Task ``t`` sets ``policies[t]`` (N, M) to the exact maximiser of F_pr on the model of
        ``counts[model_of[t]]`` ((K, M + 1, N, N)); rows of states its model has not seen keep their values,
        blind-spot states take ``start``'s row.

        Returns (new policies (T, N, M), info (T, 5): status (:mod:`.nelder_mead`'s codes), F_pr before,
        F_pr after (both on the shrunk model; NaN where kept), policy-iteration rounds, pinned states).
        """
        c = np.asarray(counts, dtype=np.float64)
        pol = np.asarray(policies, dtype=np.float64)
        out = pol.copy()
        info = np.zeros((pol.shape[0], 5))
        info[:, 1:3] = np.nan
        m = c.shape[1] - 1
        des_set = {int(d) for d in desired}
        for t in range(pol.shape[0]):
            ct = c[int(model_of[t])]
            if ct[:-1].sum() == 0:
                info[t, 0] = KEPT_EMPTY
                continue
            model = TransitionModel().fit(shrink_actions(ct, self.prior) if m > 1 else ct)
            observed = model.observed_
            if not any(observed[d] for d in des_set):
                info[t, 0] = KEPT_NO_DESIRED
                continue
            ev = FprEvaluator(model, desired)
            pinned: dict[int, np.ndarray] = {}
            if m == 1 and self.active_outside_desired:
                pinned = {int(s): np.ones(1) for s in np.flatnonzero(observed) if int(s) not in des_set}
            if m > 1 and self.blind_spots:
                with np.errstate(invalid="ignore"):
                    candidates = effect_size(ct[:-1]) < self.delta
                if candidates.any():
                    key = (*seed.spawn_key, round_index, t)
                    rng = np.random.Generator(
                        np.random.PCG64(np.random.SeedSequence(seed.entropy, spawn_key=key))
                    )
                    upper = transition_upper_bound(
                        ct[:-1],
                        rng,
                        n_boot=self.n_boot,
                        quantile=self.quantile,
                        states=np.flatnonzero(candidates),
                    )
                    with np.errstate(invalid="ignore"):
                        pinned = {int(s): start[s] for s in np.flatnonzero(candidates & (upper < self.delta))}
            ex = optimize_exact(model, ev.desired, pinned=pinned)
            new = pol[t].copy()
            new[observed] = ex.policy[observed]
            out[t] = new
            info[t] = (OPTIMISED, ev(pol[t]), ev(new), ex.iterations, len(pinned))
        return out, info
