"""S_des from an ensemble of Model 1 networks: a state is desired only if the networks agree it is good.

Why (docs/optimisation.md §4): case C's network learns little from P_s(t) at Table 1's learning rate, so the
effect it gives a rarely occupied state is near 0 and its sign follows the training seed; one network's S_des
then changed from seed to seed and sometimes held a big-loss state. K networks trained from different seeds
(:mod:`swarmkit.model1.ensemble`) give K estimates of each state's effect; :func:`confident_states` keeps the
states whose effect is positive with confidence, and the S_des search (``desired.desired_states``, mixture
query) runs on the ensemble's mean prediction over those states only.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Sequence

import numpy as np

from swarmkit.desired.search import DesiredStates, _predict, _queries, _state_labels, desired_states
from swarmkit.errors import SwarmkitError, check_is_fitted, is_fitted
from swarmkit.model1.estimator import MicroMacroModel
from swarmkit.model1.network import torch_settings


def state_effects(
    model: MicroMacroModel, observed: Sequence[int] | np.ndarray, reference: np.ndarray
) -> np.ndarray:
    """Each observed state's effect relative to the average state, as Model 1 sees it (F_g units).

    ``e_s = F(x_{s}) − F(P̄)`` with ``x_{s}`` the mixture query of the one-state set {s}. For a nearly additive
    network the mixture score of a set B is ``F(P̄) + Σ_{s∈B} e_s`` (section 3 of docs/optimisation.md), so
    the sign of ``e_s`` decides whether s belongs to S_des; the confidence rule asks whether networks
    trained from different seeds agree on it.
    """
    obs = np.asarray(observed, dtype=np.int64)
    ref = np.asarray(reference, dtype=np.float64)
    x = _queries(np.eye(len(obs), dtype=np.float32), obs, model.n_states, "mixture", ref)
    with torch_settings(model.threads):
        base = _predict(model, ref[None, :].astype(np.float32))[0]
        return _predict(model, x) - base


def t_quantile(level: float, df: int) -> float:
    """The one-sided ``level`` quantile of Student's t with ``df`` degrees of freedom (no scipy at run time).

    The density is integrated on a fine grid (Simpson) and the quantile found by bisection: accurate to
    about 1e-6 for the levels and small df used here (the test compares it with scipy).
    """
    if not 0.5 <= level < 1.0:
        raise SwarmkitError(f"confidence level {level!r}: expected a number in [0.5, 1)")
    if df < 1:
        raise SwarmkitError(f"t quantile with {df} degrees of freedom: needs at least 2 ensemble members")
    log_c = math.lgamma((df + 1) / 2) - math.lgamma(df / 2) - 0.5 * math.log(df * math.pi)

    def cdf(t: float) -> float:
        grid = np.linspace(0.0, t, 4001)
        pdf = np.exp(log_c - (df + 1) / 2 * np.log1p(grid**2 / df))
        h = grid[1] - grid[0]
        return 0.5 + h / 3 * (pdf[0] + pdf[-1] + 4 * pdf[1:-1:2].sum() + 2 * pdf[2:-1:2].sum())

    lo, hi = 0.0, 1.0
    while cdf(hi) < level:
        hi *= 2.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if cdf(mid) < level else (lo, mid)
    return 0.5 * (lo + hi)


def confident_states(
    effects: np.ndarray, level: float, *, abstain_flat: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """Which states have a positive effect with confidence ``level`` over K networks; and their t statistics.

    ``effects`` is (K, n): :func:`state_effects` of K networks trained from different seeds. Each row is
    divided by its standard deviation over the states first: how far a network moved from its initial
    weights (and so the scale of all its effects) varies between seeds, and only the sign pattern is of
    interest. A state is kept when the one-sided t bound ``mean − t_{level, K−1} · sd / √K`` is above 0.
    A network that gives every state the same effect has nothing to rank by: an error, or with
    ``abstain_flat`` a row of zeros (it votes for no state; the tie rule's use).

    Why a confidence rule: a state that the data barely inform gets an effect near 0 whose sign follows the
    seed, so "positive in this network" puts it in S_des for some seeds and not others (C's states 1, 4,
    10, 12, 18). A minimum-occupancy rule would be wrong: A's state 4 is occupied in 0.2 % of the samples
    and every network agrees that it is good.
    """
    e = np.asarray(effects, dtype=np.float64)
    if e.ndim != 2 or e.shape[0] < 2:
        raise SwarmkitError(
            f"effects have shape {e.shape}: the confidence rule needs (K >= 2 networks, n states)"
        )
    scale = e.std(axis=1, keepdims=True)
    flat = (scale <= 0)[:, 0]
    if flat.any() and (not abstain_flat or flat.all()):
        raise SwarmkitError("a network gives every state the same effect: it has learned nothing to rank by")
    z = np.where(flat[:, None], 0.0, e / np.where(flat[:, None], 1.0, scale))
    k = z.shape[0]
    mean, sd = z.mean(axis=0), z.std(axis=0, ddof=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(sd > 0, mean / (sd / math.sqrt(k)), np.sign(mean) * np.inf)
    return t > t_quantile(level, k - 1), t


class EnsembleMean:
    """The mean prediction of K Model 1 networks of one case: a model for the S_des search."""

    def __init__(self, members: Sequence[MicroMacroModel]) -> None:
        if not members:
            raise SwarmkitError("an ensemble needs at least one Model 1")
        cases = {m.case for m in members}
        widths = {m.n_states for m in members}
        if len(cases) > 1 or len(widths) > 1:
            raise SwarmkitError(
                f"ensemble members disagree on case {sorted(map(str, cases))} or N {sorted(widths)}"
            )
        self.members = list(members)
        self.case = members[0].case
        self.n_states = members[0].n_states
        self.threads = members[0].threads

    def __is_fitted__(self) -> bool:
        return all(is_fitted(m) for m in self.members)

    def _forward_states(self, x: np.ndarray) -> np.ndarray:
        return np.mean([m._forward_states(x) for m in self.members], axis=0)


class _Shrunk:
    """A model seen through ``x -> P̄ + f · (x − P̄)``: the mixture query over a subset of the observed states.

    ``desired_states`` gives each state of B ``1/n_c`` of the robots (``n_c``: the states it searches);
    the confident states must be queried as in the full search, with ``1/n`` each (``n`` observed states), so
    that a set scores the same whether or not the rule removed other states. Both queries lie on the line
    through P̄, and ``f = n_c / n`` maps one onto the other exactly.
    """

    def __init__(self, model: EnsembleMean, reference: np.ndarray, factor: float) -> None:
        self.model, self.factor = model, factor
        self.reference = np.asarray(reference, dtype=np.float32)
        self.case, self.n_states, self.threads = model.case, model.n_states, model.threads

    def __is_fitted__(self) -> bool:
        return is_fitted(self.model)

    def _forward_states(self, x: np.ndarray) -> np.ndarray:
        return self.model._forward_states(self.reference + self.factor * (x - self.reference))


#: How an ensemble's S_des is decided (``desired.resolve``; docs/optimisation.md § 4c).
RESOLVE = ("mean", "confidence", "tie")


def member_scores(
    members: Sequence[MicroMacroModel],
    sets: Sequence[Sequence[int]],
    observed: np.ndarray,
    reference: np.ndarray,
) -> np.ndarray:
    """(K, T): each member's mixture score of each set (F_g units), each state of a set given 1/n of the
    robots (n: the ``observed`` states), as the search gives it (:class:`_Shrunk` too, over fewer states)."""
    obs = np.asarray(observed, dtype=np.int64)
    pos = {int(s): i for i, s in enumerate(obs)}
    bits = np.zeros((len(sets), len(obs)), dtype=np.float32)
    for row, states in enumerate(sets):
        bits[row, [pos[int(s)] for s in states]] = 1.0
    x = _queries(bits, obs, members[0].n_states, "mixture", np.asarray(reference, dtype=np.float64))
    with torch_settings(members[0].threads):
        return np.stack([_predict(m, x) for m in members]).astype(np.float64)


def near_ties(scores: np.ndarray, level: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Which of the mean network's best sets the members cannot tell from the best (column 0).

    ``scores`` is (K, T): member k's score of set j, the sets in the mean network's order. For set j the
    members' differences ``d_k = F_k(best) − F_k(B_j)`` are a sample of how much better the best is; B_j is
    *tied* with it when the one-sided t bound at ``level`` does not put the mean difference above 0
    (``mean(d) <= t_{level, K−1} · sd(d) / √K``): another K networks of other seeds could rank B_j first.
    Returns the tie mask (column 0 is always tied), the mean differences and their standard errors.
    """
    s = np.asarray(scores, dtype=np.float64)
    k = s.shape[0]
    d = s[:, :1] - s
    mean = d.mean(axis=0)
    if k < 2:
        return np.arange(s.shape[1]) == 0, mean, np.zeros_like(mean)
    se = d.std(axis=0, ddof=1) / math.sqrt(k)
    tied = mean <= t_quantile(level, k - 1) * se
    tied[0] = True
    return tied, mean, se


def desired_states_ensemble(
    members: Sequence[MicroMacroModel],
    observed_states: Sequence[int] | np.ndarray,
    *,
    reference: np.ndarray,
    level: float,
    resolve: str = "mean",
    method: str = "auto",
    seed: int = 0,
    top: int = 10,
    ga_settings: dict[str, float | int] | None = None,
) -> DesiredStates:
    """S_des from K networks: the mixture query's best set of the ensemble mean, decided by ``resolve``.

    * ``mean``: the best set of the mean network over every observed state.
    * ``confidence``: only the states that :func:`confident_states` keeps are searched (the others are held at
      their share of P̄, like unobserved ones); the rest is the search of the mean network over them.
    * ``tie``: the mean network's best sets that the members cannot tell from its best (:func:`near_ties` at
      ``level``) are a near-tie; it is resolved state by state: S_des holds the states every tied set holds,
      and of the states the tied sets differ in, those whose effect is positive with confidence ``level``
      over the members (:func:`confident_states`). A clear winner is kept as it is.

    With one member every rule is :func:`desired_states` with the mixture query. The answer's ``tie``
    records the near-tie (the sets, their mean scores, the members' spread) and how it was resolved.
    """
    if resolve not in RESOLVE:
        raise SwarmkitError(f"resolve={resolve!r}: expected one of {', '.join(RESOLVE)}")
    members = list(members)
    search = functools.partial(
        desired_states,
        method=method,
        seed=seed,
        top=max(top, 32) if resolve == "tie" else top,
        query="mixture",
        ga_settings=ga_settings,
        reference=reference,
    )
    if len(members) == 1:
        result = search(members[0], observed_states)
        return dataclasses.replace(result, top=result.top[:top])
    obs = np.unique(np.asarray(observed_states, dtype=np.int64))
    ens = EnsembleMean(members)
    check_is_fitted(ens)
    effects = np.stack([state_effects(m, obs, reference) for m in members])
    keep, t = confident_states(effects, level, abstain_flat=resolve != "confidence")
    if resolve == "confidence":
        if not keep.any():
            raise SwarmkitError(
                f"no state has a positive effect with confidence {level} over {len(members)} Model 1 "
                "networks: S_des would be empty (train more members or lower the level)"
            )
        result = search(_Shrunk(ens, reference, int(keep.sum()) / len(obs)), obs[keep])
    else:
        result = search(ens, obs)
    sets = [s for s, _ in result.top]
    scores = member_scores(members, sets, obs, reference)
    tied, gap, se = near_ties(scores, level)
    tied_sets = [set(s) for s, on in zip(sets, tied, strict=True) if on]
    common = set.intersection(*tied_sets)
    differing = sorted(set.union(*tied_sets) - common)
    confident = {int(s) for s in obs[keep]}
    how = {
        "mean": "the mean network's best set",
        "confidence": "the mean network's best set among the confident states",
        "tie": "the states every tied set holds, and of the others those confident at the level",
    }[resolve]
    desired = result.desired
    if resolve == "tie":
        desired = tuple(sorted(common | (confident & set(differing))))
        if not desired:  # nothing in common, nothing confident: the members know nothing better
            desired = result.desired
            how = "unresolved (no state in every tied set, none confident): the mean network's best set"
    if len(tied_sets) == 1:
        how = "clear winner"
    tie = {
        "rule": "sets whose mean score is within t_{level,K-1} standard errors of the members' differences",
        "level": level,
        "among_best": len(sets),
        "sets": [
            {"states": list(s), "predicted_fitness": float(f), "below_best": float(g), "se": float(e)}
            for (s, f), g, e, on in zip(result.top, gap, se, tied, strict=True)
            if on
        ],
        "differing": differing,
        "resolved": how,
        "desired": list(desired),
    }
    record = {
        "rule": "one-sided t bound over members of the scale-normalised one-state mixture effects > 0",
        "level": level,
        "members": [m.seed for m in members],
        "states": [int(s) for s in obs],
        "effects": [[float(v) for v in row] for row in effects],
        "t": [float(v) for v in t],
        "t_critical": t_quantile(level, len(members) - 1),
        "confident": sorted(confident),
    }
    if desired != result.desired:
        fitness = float(member_scores(members, [desired], obs, reference).mean())
        top_sets = ((desired, fitness), *[(s, f) for s, f in result.top if s != desired])
    else:
        fitness, top_sets = result.predicted_fitness, result.top
    all_labels = _state_labels(ens.case, ens.n_states)
    return dataclasses.replace(
        result,
        desired=desired,
        labels=tuple(all_labels[s] for s in desired),
        predicted_fitness=fitness,
        top=tuple(top_sets)[:top],
        observed=tuple(int(s) for s in obs),
        unobserved=tuple(s for s in range(ens.n_states) if s not in set(obs.tolist())),
        confidence=record,
        tie=tie,
    )


__all__ = [
    "RESOLVE",
    "EnsembleMean",
    "confident_states",
    "desired_states_ensemble",
    "member_scores",
    "near_ties",
    "state_effects",
    "t_quantile",
]
