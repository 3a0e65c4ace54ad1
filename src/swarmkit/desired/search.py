"""The desired local states S_des: the set of states that, occupied together, Model 1 rates best.

The paper looks for a binary vector B over the N local states that maximises F_nn(B) and calls the states with
B_s = 1 the desired states. Two choices (both rows of ``docs/fidelity.md``):

* **Query as fractions.** The network was trained on P_s(t), fractions of robots that sum to 1, so a set B is
  queried as B / sum(B): "all robots spread evenly over the states of B". The original fed the raw 0/1 vector,
  a point far outside the training distribution (``query="binary"`` reproduces it).
  Caveat, measured on simulated A and B1 data: a mixture B / sum(B) scores roughly the *average* of its
  states' values, so for a nearly additive network the best set is a single state (A: {2}, B1: {3}),
  whereas the binary query scores roughly their *sum* and returns every state with a positive effect
  (A: {1, 2, 3, 4}, B1: {1..15}, close to the paper's {1..5} and {1..15}). The default follows the design
  of record; compare both (``top`` lists the runners-up) before relying on either.
* **Observed states only.** A state that never occurs in the training data carries no information: the
  network's answer for it is an artefact of its initial weights. Such states are kept at 0 and reported.

With N observed states the search space has 2^N - 1 non-empty sets, so up to N = 20 (a million sets) every set
is evaluated in a few batched forward passes and the answer is exact. Beyond that (or on request) DEAP's
genetic algorithm runs with the original's settings, plus a hall of fame so that the best set ever seen is
returned (the original returned the best of the final population).
"""

from __future__ import annotations

import json
import random
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from swarmkit.data.runs import RunSet
from swarmkit.errors import SwarmkitError, check_is_fitted
from swarmkit.model1.estimator import MicroMacroModel
from swarmkit.model1.network import torch_settings as _torch_settings

#: Largest number of observed states searched exhaustively by ``method="auto"``.
EXHAUSTIVE_MAX = 20

#: Rows per forward pass of the exhaustive search.
CHUNK = 1 << 16

#: The original's GA settings (docs/design.md, "S_des, the original's GA").
GA_DEFAULTS: dict[str, float | int] = {
    "population": 100,
    "generations": 500,
    "cx_prob": 0.5,
    "cx_indpb": 0.1,
    "mut_prob": 0.2,
    "mut_indpb": 0.05,
    "tournament": 3,
}


@dataclass(frozen=True)
class DesiredStates:
    """The outcome of the S_des search.

    Attributes:
        case: the model's case study (None for a model without one).
        method: ``"exhaustive"`` or ``"ga"``.
        query: ``"fractions"`` (B / sum(B)) or ``"binary"`` (raw 0/1, the original).
        desired: ids of the desired states (ascending).
        labels: their labels.
        predicted_fitness: Model 1's F_g for the desired set, in F_g units.
        top: the best sets found, best first: ``(state ids, predicted F_g)``.
        observed: the states that occur in the training data (the search space).
        unobserved: the states that never occur (never selected).
        n_evaluated: number of distinct sets whose prediction was computed.
        seed: the GA's seed (recorded for the exhaustive search too, which does not use it).
        ga_settings: the GA's settings (empty for the exhaustive search).
        confidence: for an ensemble (:mod:`swarmkit.desired.ensemble`): the members' seeds, the level, each
            state's effect per member and its t statistic, and the confident states (empty for one network).
    """

    case: str | None
    method: str
    query: str
    desired: tuple[int, ...]
    labels: tuple[str, ...]
    predicted_fitness: float
    top: tuple[tuple[tuple[int, ...], float], ...]
    observed: tuple[int, ...]
    unobserved: tuple[int, ...]
    n_evaluated: int
    seed: int
    ga_settings: dict[str, float | int] = field(default_factory=dict)
    confidence: dict[str, Any] = field(default_factory=dict)
    tie: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict; ``case`` and ``desired`` are the keys the policy optimiser reads."""
        return {
            "case": self.case,
            "desired": list(self.desired),
            "labels": list(self.labels),
            "predicted_fitness": self.predicted_fitness,
            "method": self.method,
            "query": self.query,
            "top": [{"states": list(s), "predicted_fitness": f} for s, f in self.top],
            "observed": list(self.observed),
            "unobserved": list(self.unobserved),
            "n_evaluated": self.n_evaluated,
            "seed": self.seed,
            "ga_settings": dict(self.ga_settings),
            **({"confidence": dict(self.confidence)} if self.confidence else {}),
            **({"tie": dict(self.tie)} if self.tie else {}),
        }

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2, ensure_ascii=False)


def mean_distribution(runs: RunSet | Iterable) -> np.ndarray:
    """P̄: the mean of P_s(t) over every training sample (the mixture query's reference point)."""
    x, _, _ = RunSet.of(runs).stacked()
    if x.shape[0] == 0:
        raise SwarmkitError("the training set has no samples: no mean distribution")
    mean = x.astype(np.float64).mean(axis=0)
    return mean / mean.sum()


def observed_states(runs: RunSet | Iterable, n_states: int | None = None) -> np.ndarray:
    """Ids of the states that some robot occupied at some logged instant of the runs (ascending int64)."""
    rs = RunSet.of(runs)
    if rs.n_runs == 0:
        raise SwarmkitError(f"dataset {rs.path or rs.name}: has no runs; cannot tell which states occur")
    n = rs.n_states if n_states is None else n_states
    seen = np.zeros(n, dtype=bool)
    for r in rs.runs:
        seen |= (r.P_s > 0).any(axis=0)
    return np.flatnonzero(seen)


def _state_labels(case: str | None, n_states: int) -> tuple[str, ...]:
    if case is not None:
        from swarmkit.cases import CASES

        c = CASES.get(case)
        if c is not None and c.n_states == n_states:
            return c.state_labels
    return tuple(f"s{s}" for s in range(n_states))


QUERIES = ("binary", "fractions", "mixture")


def _queries(
    bits: np.ndarray, obs: np.ndarray, n_states: int, query: str, reference: np.ndarray | None = None
) -> np.ndarray:
    """Network inputs (float32, (n, n_states)) for 0/1 rows over the observed states.

    ``mixture``: ``(1 − |B|/n) · P̄ + B/n`` with ``n`` the number of observed states and ``P̄`` the mean
    training distribution (``reference``): each state of B receives 1/n of the robots, the others stay
    spread as in training. Every query is a distribution near the training data, and to first order
    ``F(x_B) − F(P̄) = (1/n) Σ_{s∈B} (∂F/∂P_s − P̄·∇F)``: the sum of each state's effect *relative to the
    average state*, which the data identify (the raw 0/1 query's zero point is not identified: fractions
    sum to 1, so a network may move any constant between its biases and its input weights).
    """
    x = np.zeros((bits.shape[0], n_states), dtype=np.float32)
    x[:, obs] = bits
    if query == "fractions":
        x /= x.sum(axis=1, keepdims=True)
    elif query == "mixture":
        if reference is None:  # pragma: no cover - checked by desired_states
            raise ValueError("the mixture query needs the reference distribution")
        n = len(obs)
        x = (1.0 - x.sum(axis=1, keepdims=True) / n) * reference[None, :].astype(np.float32) + x / n
    return x


def _predict(model: MicroMacroModel, x: np.ndarray) -> np.ndarray:
    """F_g of swarms with the state fractions ``x`` (n, N): for a model with memory, swarms that have held
    them (what "desired" means for it: :mod:`swarmkit.model1.memory`)."""
    return model._forward_states(x)


def _exhaustive(
    model: MicroMacroModel, obs: np.ndarray, query: str, top: int, reference: np.ndarray | None
) -> tuple[list[tuple[int, float]], int]:
    """All 2^n - 1 non-empty sets; returns the ``top`` best (code, F) pairs, best first, ties by code."""
    n = len(obs)
    total = (1 << n) - 1
    shifts = np.arange(n, dtype=np.int64)
    best_codes = np.zeros(0, dtype=np.int64)
    best_f = np.zeros(0)
    for start in range(1, total + 1, CHUNK):
        codes = np.arange(start, min(start + CHUNK, total + 1), dtype=np.int64)
        bits = ((codes[:, None] >> shifts) & 1).astype(np.float32)
        f = _predict(model, _queries(bits, obs, model.n_states, query, reference))
        codes = np.concatenate([best_codes, codes])
        f = np.concatenate([best_f, f])
        keep = np.lexsort((codes, -f))[:top]
        best_codes, best_f = codes[keep], f[keep]
    return [(int(c), float(v)) for c, v in zip(best_codes, best_f, strict=True)], total


def _code_states(code: int, obs: np.ndarray) -> tuple[int, ...]:
    return tuple(int(obs[i]) for i in range(len(obs)) if code >> i & 1)


def _ga(
    model: MicroMacroModel,
    obs: np.ndarray,
    query: str,
    top: int,
    seed: int,
    settings: dict[str, float | int],
    reference: np.ndarray | None,
) -> tuple[list[tuple[tuple[int, ...], float]], int]:
    """DEAP's GA over 0/1 genomes on the observed states (the original's operators), with a hall of fame.

    DEAP draws from Python's global ``random``: it is seeded here and the caller's state is restored after.
    Fitness is deterministic, so predictions are cached per genome and each generation is one forward pass.
    """
    from deap import base, creator, tools

    if not hasattr(creator, "SwarmkitDesFitness"):
        creator.create("SwarmkitDesFitness", base.Fitness, weights=(1.0,))
    if not hasattr(creator, "SwarmkitDesIndividual"):
        creator.create("SwarmkitDesIndividual", list, fitness=creator.SwarmkitDesFitness)
    n = len(obs)
    cache: dict[tuple[int, ...], float] = {}

    def evaluate_all(individuals: Sequence[Any]) -> None:
        todo = sorted({tuple(ind) for ind in individuals if tuple(ind) not in cache and any(ind)})
        if todo:
            bits = np.array(todo, dtype=np.float32)
            for key, value in zip(
                todo, _predict(model, _queries(bits, obs, model.n_states, query, reference)), strict=True
            ):
                cache[key] = float(value)
        for ind in individuals:
            key = tuple(ind)
            # The empty set is no answer (and B / sum(B) is undefined for it): worst possible fitness.
            ind.fitness.values = (cache[key] if any(key) else -np.inf,)

    tb = base.Toolbox()
    tb.register("gene", random.randint, 0, 1)
    tb.register("individual", tools.initRepeat, creator.SwarmkitDesIndividual, tb.gene, n)
    tb.register("population", tools.initRepeat, list, tb.individual)
    tb.register("mate", tools.cxUniform, indpb=settings["cx_indpb"])
    tb.register("mutate", tools.mutUniformInt, low=0, up=1, indpb=settings["mut_indpb"])
    tb.register("select", tools.selTournament, tournsize=int(settings["tournament"]))

    saved = random.getstate()
    random.seed(seed)
    try:
        pop = tb.population(n=int(settings["population"]))
        hof = tools.HallOfFame(max(1, top))
        evaluate_all(pop)
        hof.update(pop)
        for _ in range(int(settings["generations"])):
            offspring = [tb.clone(ind) for ind in tb.select(pop, len(pop))]
            for a, b in zip(offspring[::2], offspring[1::2], strict=False):
                if random.random() < settings["cx_prob"]:
                    tb.mate(a, b)
            for ind in offspring:
                if random.random() < settings["mut_prob"]:
                    tb.mutate(ind)
            evaluate_all(offspring)
            pop[:] = offspring
            hof.update(pop)
    finally:
        random.setstate(saved)
    found = [(tuple(int(obs[i]) for i in range(n) if ind[i]), ind.fitness.values[0]) for ind in hof]
    found = [(s, float(f)) for s, f in found if s]
    return found, len(cache)


def desired_states(
    model: MicroMacroModel,
    observed_states: Sequence[int] | np.ndarray,
    *,
    method: str = "auto",
    seed: int = 0,
    top: int = 10,
    query: str = "fractions",
    ga_settings: dict[str, float | int] | None = None,
    reference: np.ndarray | None = None,
) -> DesiredStates:
    """Maximise Model 1 over the non-empty sets of observed states.

    Args:
        model: a trained :class:`~swarmkit.model1.estimator.MicroMacroModel`.
        observed_states: ids of the states that occur in the training data (see :func:`observed_states`), or a
            boolean mask of length N. Other states are always 0.
        method: ``"exhaustive"`` (all 2^N - 1 sets), ``"ga"`` (DEAP, the original's settings) or ``"auto"``
            (exhaustive when at most :data:`EXHAUSTIVE_MAX` states are observed).
        seed: the GA's seed.
        top: how many of the best sets to report.
        query: ``"fractions"`` (B / sum(B), the training distribution), ``"binary"`` (raw 0/1, the
            original) or ``"mixture"`` (each state of B gets 1/n of the robots, the rest as ``reference``).
        ga_settings: overrides of :data:`GA_DEFAULTS`.
        reference: (N,) the mean training distribution P̄ (needed by the mixture query; see
            :func:`mean_distribution`).
    """
    check_is_fitted(model)
    n_states = model.n_states
    obs = np.asarray(observed_states)
    if obs.dtype == bool:
        if obs.shape != (n_states,):
            raise SwarmkitError(f"observed_states mask has shape {obs.shape}: expected ({n_states},)")
        obs = np.flatnonzero(obs)
    obs = np.unique(obs.astype(np.int64))
    if obs.size == 0:
        raise SwarmkitError(
            "observed_states is empty: no state occurs in the training data, nothing to search"
        )
    if obs[0] < 0 or obs[-1] >= n_states:
        raise SwarmkitError(f"observed_states {obs.tolist()}: ids must lie in 0..{n_states - 1}")
    if method not in ("auto", "exhaustive", "ga"):
        raise SwarmkitError(f"method={method!r}: expected 'auto', 'exhaustive' or 'ga'")
    if query not in QUERIES:
        raise SwarmkitError(f"query={query!r}: expected one of {', '.join(QUERIES)}")
    if query == "mixture":
        if reference is None:
            raise SwarmkitError("the mixture query needs the mean training distribution (reference)")
        reference = np.asarray(reference, dtype=np.float64)
        if reference.shape != (n_states,) or not np.isclose(reference.sum(), 1.0) or (reference < 0).any():
            raise SwarmkitError(f"reference must be a distribution over {n_states} states")
    if not isinstance(top, int) or top < 1:
        raise SwarmkitError(f"top={top!r}: expected an integer >= 1")
    unknown = sorted(set(ga_settings or {}) - set(GA_DEFAULTS))
    if unknown:
        raise SwarmkitError(
            f"ga_settings: unknown key(s) {', '.join(unknown)}; expected {', '.join(GA_DEFAULTS)}"
        )
    if method == "auto":
        method = "exhaustive" if obs.size <= EXHAUSTIVE_MAX else "ga"
    if method == "exhaustive" and obs.size > 30:
        raise SwarmkitError(
            f"method='exhaustive' with {obs.size} observed states means 2^{obs.size} sets; use method='ga'"
        )

    settings: dict[str, float | int] = {}
    with _torch_settings(model.threads):
        if method == "exhaustive":
            best, n_eval = _exhaustive(model, obs, query, top, reference)
            found = [(_code_states(c, obs), f) for c, f in best]
        else:
            settings = {**GA_DEFAULTS, **(ga_settings or {})}
            found, n_eval = _ga(model, obs, query, top, seed, settings, reference)
    desired, fitness = found[0]
    labels_all = _state_labels(model.case, n_states)
    return DesiredStates(
        case=model.case,
        method=method,
        query=query,
        desired=tuple(sorted(desired)),
        labels=tuple(labels_all[s] for s in sorted(desired)),
        predicted_fitness=fitness,
        top=tuple((tuple(sorted(s)), f) for s, f in found[:top]),
        observed=tuple(int(s) for s in obs),
        unobserved=tuple(s for s in range(n_states) if s not in set(obs.tolist())),
        n_evaluated=int(n_eval),
        seed=seed,
        ga_settings=settings,
    )


__all__ = [
    "EXHAUSTIVE_MAX",
    "GA_DEFAULTS",
    "DesiredStates",
    "desired_states",
    "mean_distribution",
    "observed_states",
]
