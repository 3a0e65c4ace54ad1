"""Model-based policy optimisation: a genetic algorithm that maximises F_pr (paper section
"Model-based policy optimization").

The GA is the original's (docs/design.md, "The policy GA"), built from DEAP's operators:

* genome: the policy, flat and row-major (gene ``s·M + k`` is ``π(s, a_k)``), genes i.i.d. U[0, 1);
* population 20, 500 generations;
* ``selTournament(tournsize=3)``; ``cxUniform(indpb=0.1)`` on consecutive pairs with probability 0.5;
  ``mutPolynomialBounded(eta=0.1, low=0, up=1, indpb=0.1)`` with probability 0.2;
* every offspring re-evaluated, the whole population replaced (no elitism).

Two things are added (docs/design.md, "What we fix in the pipeline"): a **hall of fame**, so the best
policy ever evaluated is returned
(the original returned the best of the final population, which without elitism can be worse than one seen
earlier), and the optional lower bound **ε** of the paper's Remark (every policy entry ≥ ε; 0 = off, as in
the paper's experiments). States that never occur in the training counts are not optimised: their rows of
the returned policy are the training (mean random) policy.

Two further choices (docs/optimisation.md):

* ``method="exact"`` replaces the GA by the exact maximum of F_pr (:mod:`swarmkit.optimize.mdp`, policy
  iteration on the average-reward MDP that F_pr is); ``"ga"`` is the paper's method.
* ``pinned`` states (the blind spots of :mod:`swarmkit.optimize.blindspots`) keep the training policy's row,
  in the GA's fitness (the genes of those rows are reset before every evaluation, so they never change) as
  well as in the result.

Randomness: DEAP's operators draw from Python's global :mod:`random`. It is seeded from ``seed`` for the
run and the caller's state is restored afterwards, so a run is reproducible and leaves no trace on other
users of :mod:`random` (not thread-safe: do not run two optimisations in threads of one process).
"""

from __future__ import annotations

import math
import random
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from deap import tools

from swarmkit.errors import SwarmkitError
from swarmkit.model2.estimator import TransitionModel, mean_random_policy
from swarmkit.optimize import ga
from swarmkit.optimize.pagerank import FprEvaluator, check_epsilon

#: The original's GA settings (docs/design.md, "The policy GA").
POPULATION = 20
GENERATIONS = 500
METHODS = ("ga", "exact")


@dataclass
class OptimizationResult:
    """Outcome of :func:`optimize_policy`.

    Attributes:
        policy: (N, M) the best policy ever evaluated (hall of fame), decoded (ε applied; rows of states
            without information set to the training policy).
        fitness: F_pr of ``policy``.
        initial_policy: the reference policy (the training model's mean random policy).
        initial_fitness: F_pr of ``initial_policy``.
        logbook: one dict per generation (0 = the initial population): gen, nevals, max, mean, std, min of
            the population's F_pr.
        desired: desired states used (observed ones); dropped_desired: desired states without information.
        unobserved: states without information (not optimised).
        seed, population, generations, epsilon: the settings used.
        method: ``"ga"`` or ``"exact"``.
        blind_spots: states pinned to the training policy (not optimised).
        caveats: for ``"exact"``, the reasons the result may not be the exact maximum (empty: exact).
    """

    policy: np.ndarray
    fitness: float
    initial_policy: np.ndarray
    initial_fitness: float
    logbook: list[dict[str, float]]
    desired: list[int]
    dropped_desired: list[int]
    unobserved: list[int]
    seed: int
    population: int
    generations: int
    epsilon: float
    method: str
    case: str | None = None
    blind_spots: list[int] = field(default_factory=list)
    caveats: list[str] = field(default_factory=list)

    def summary(self) -> dict[str, Any]:
        """JSON-ready record of the run (settings, F_pr before/after, logbook), stored beside the policy."""
        return {
            "case": self.case,
            "method": self.method,
            "seed": self.seed,
            "population": self.population,
            "generations": self.generations,
            "epsilon": self.epsilon,
            "desired": self.desired,
            "dropped_desired": self.dropped_desired,
            "unobserved": self.unobserved,
            "blind_spots": self.blind_spots,
            "caveats": self.caveats,
            "fpr_initial": self.initial_fitness,
            "fpr_best": self.fitness,
            "logbook": self.logbook,
        }


def _seed_int(seed: int | np.random.SeedSequence) -> int:
    if isinstance(seed, np.random.SeedSequence):
        from swarmkit.seeding import int_seed

        return int_seed(seed)
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or int(seed) < 0:
        raise SwarmkitError(f"seed {seed!r} must be a non-negative integer")
    return int(seed)


def optimize_policy(
    model: TransitionModel,
    desired: Iterable[int] | np.ndarray,
    *,
    seed: int | np.random.SeedSequence,
    population: int = POPULATION,
    generations: int = GENERATIONS,
    epsilon: float = 0.0,
    method: str,
    pinned: Sequence[int] = (),
    progress: bool = True,
) -> OptimizationResult:
    """Find the policy that maximises F_pr under ``model`` for ``desired``.

    ``method`` (no default of its own: the one default is the ``optimize`` step's setting,
    ``swarmkit.steps.optimize.Settings.method``): ``"ga"``, the original's GA + hall of fame; ``"exact"``,
    policy iteration
    (:mod:`swarmkit.optimize.mdp`; the GA settings and the seed are then unused but recorded). ``epsilon`` > 0
    bounds every policy entry from below (bernoulli: genes clipped to [ε, 1]; categorical: normalised rows
    mixed with the uniform row, ``(1 − Mε)·row + ε``). ``pinned`` states keep the training policy's row. Same
    seed → identical result."""
    if method not in METHODS:
        raise SwarmkitError(
            f"optimisation method {method!r} is unknown; expected one of {', '.join(METHODS)}"
        )
    if population < 2:
        raise SwarmkitError(f"population {population} is too small; expected at least 2")
    if generations < 0:
        raise SwarmkitError(f"generations {generations} must be >= 0")
    check_epsilon(epsilon, model.n_actions_)
    ev = FprEvaluator(model, desired, epsilon=epsilon)
    n, m = model.n_states_, model.n_actions_
    seed_int = _seed_int(seed)
    initial = mean_random_policy(n, m)
    pinned = sorted({int(s) for s in pinned})
    bad = [s for s in pinned if not 0 <= s < n]
    if bad:
        raise SwarmkitError(f"pinned state(s) {bad} out of range 0..{n - 1}")
    common = {
        "initial_policy": initial,
        "initial_fitness": ev(initial),
        "desired": [int(s) for s in ev.desired],
        "dropped_desired": [int(s) for s in ev.dropped],
        "unobserved": model.unobserved,
        "seed": seed_int,
        "population": population,
        "generations": generations,
        "epsilon": float(epsilon),
        "case": model.case,
        "method": method,
        "blind_spots": pinned,
    }
    if method == "exact":
        from swarmkit.optimize.mdp import optimize_exact

        ex = optimize_exact(model, ev.desired, epsilon=epsilon, pinned={s: initial[s] for s in pinned})
        return OptimizationResult(
            policy=ex.policy, fitness=ex.fitness, logbook=[], caveats=ex.caveats, **common
        )
    # Pinned genes hold the training policy's values, which decode to exactly its rows (0.5 -> 0.5 for one
    # action; a uniform row -> the uniform row, also after the epsilon mix).
    pins = [(s * m + k, float(initial[s, k])) for s in pinned for k in range(m)]

    def evaluate(pop: list[ga.Individual]) -> np.ndarray:
        for ind in pop:
            for g, v in pins:
                ind[g] = v
        fit = ev.genomes(np.array(pop, dtype=np.float64))
        for ind, f in zip(pop, fit, strict=True):
            ind.fitness.values = (float(f),)
        return fit

    logbook = tools.Logbook()
    logbook.header = ["gen", "nevals", "max", "mean", "std", "min"]

    def record(gen: int, fit: np.ndarray) -> None:
        logbook.record(
            gen=gen,
            nevals=len(fit),
            max=float(fit.max()),
            mean=float(fit.mean()),
            std=float(fit.std()),
            min=float(fit.min()),
        )

    hof = tools.HallOfFame(1, similar=lambda a, b: list(a) == list(b))
    saved_state = random.getstate()
    try:
        random.seed(seed_int)
        pop = [ga.Individual(random.random() for _ in range(n * m)) for _ in range(population)]
        record(0, evaluate(pop))
        hof.update(pop)
        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=generations, desc="PageRank GA", unit="gen", leave=False)
        for gen in range(1, generations + 1):
            # Every offspring is re-evaluated, as the original (F_pr is deterministic: this only costs time;
            # kept so the loop is the original's for any fitness).
            offspring = ga.offspring(pop)
            pop[:] = offspring
            fit = evaluate(pop)
            record(gen, fit)
            hof.update(pop)
            if bar is not None:
                bar.update(1)
                if gen % 25 == 0:
                    bar.set_postfix(best=f"{hof[0].fitness.values[0]:.4f}")
        if bar is not None:
            bar.close()
    finally:
        random.setstate(saved_state)

    best = ev.decode(np.asarray(hof[0], dtype=np.float64))
    unobserved = model.unobserved
    default = np.clip(initial, epsilon, 1.0)
    if unobserved:
        best[unobserved] = default[unobserved]
    best_fit = ev(best)
    hof_fit = hof[0].fitness.values[0]
    if not math.isclose(best_fit, hof_fit, rel_tol=1e-9, abs_tol=1e-12):  # pragma: no cover - invariant
        raise RuntimeError(f"decoded best policy has F_pr {best_fit}, its genome had {hof_fit}")
    return OptimizationResult(policy=best, fitness=best_fit, logbook=[dict(r) for r in logbook], **common)
