"""The original's genetic operators (DEAP, via :mod:`swarmkit.optimize.ga`) on a population of genes, and
their seeds.

The operators draw from Python's global :mod:`random` (DEAP uses it); the evolution keeps a private
``random.Random``, seeded from ``step_seed(root_seed, case, "evolution/ga", rep)`` (not from the variant, so
the standard and the model-based evolution of one ``rep`` start from the same initial population: a paired
comparison), swapped into :mod:`random` only around DEAP calls (:func:`swarmkit.optimize.ga.private_random`).
The hybrid's optimiser seeds come from a numpy generator on ``step_seed(root_seed, case,
"evolution/<variant>/models", rep)``."""

from __future__ import annotations

import random

import numpy as np

from swarmkit import seeding
from swarmkit.evolution.settings import EvolutionSettings
from swarmkit.optimize import ga


def ga_random(settings: EvolutionSettings, case: str) -> random.Random:
    """The evolution's private Python random state (the GA's operators)."""
    return random.Random(
        seeding.int_seed(seeding.step_seed(settings.root_seed, case, "evolution/ga", settings.rep))
    )


def models_rng(settings: EvolutionSettings, case: str) -> np.random.Generator:
    """The hybrid's generator (Model 1's initial weights, the S_des and PageRank optimisers' seeds)."""
    step = f"evolution/{settings.variant}/models"
    return seeding.rng(seeding.step_seed(settings.root_seed, case, step, settings.rep))


def vary(genes: np.ndarray, fitness: np.ndarray, rng: random.Random) -> np.ndarray:
    """One generation of the original's variation: tournament 3, cxUniform, polynomial-bounded mutation.

    ``genes`` (P, L) and ``fitness`` (P,) are the current population; returns the offspring's genes (P, L).
    Every offspring is re-evaluated by the caller (no fitness is inherited: the fitness is noisy).
    """
    with ga.private_random(rng):
        pop = []
        for g, f in zip(genes.tolist(), fitness.tolist(), strict=True):
            ind = ga.Individual(g)
            ind.fitness.values = (f,)
            pop.append(ind)
        offspring = ga.offspring(pop)
    return np.array(offspring, dtype=np.float64).reshape(genes.shape)


def initial_genes(population: int, length: int, rng: random.Random) -> np.ndarray:
    """The original's initial population: i.i.d. ``random.random()`` genes (U[0, 1))."""
    with ga.private_random(rng):
        rows = [[random.random() for _ in range(length)] for _ in range(population)]
    return np.array(rows, dtype=np.float64).reshape(population, length)


__all__ = ["ga_random", "initial_genes", "models_rng", "vary"]
