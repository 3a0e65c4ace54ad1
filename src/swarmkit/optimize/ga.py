"""The original's float genetic algorithm, shared by the PageRank optimiser and the evolutions.

Operators (SI_framework ``classes/evolution.py``): tournament selection of size 3; ``cxUniform(indpb=0.1)`` on
consecutive pairs with probability 0.5; ``mutPolynomialBounded(eta=0.1, low=0, up=1, indpb=0.1)`` with
probability 0.2; every offspring re-evaluated (no fitness is inherited), no elitism.

DEAP's operators draw from Python's global :mod:`random`; :func:`private_random` lends them a private
generator's state and restores the caller's, so a GA is reproducible from its seed and leaves the rest of the
program's randomness alone.
"""

from __future__ import annotations

import contextlib
import random
from collections.abc import Iterable, Iterator

from deap import base, tools

TOURNAMENT_SIZE = 3
P_CROSSOVER = 0.5
CX_INDPB = 0.1
P_MUTATION = 0.2
MUT_ETA = 0.1
MUT_INDPB = 0.1


class Fitness(base.Fitness):
    """A single maximised objective."""

    weights = (1.0,)


class Individual(list):
    """A genome (floats in [0, 1]) with a DEAP fitness; a private class, so no global ``creator`` state."""

    def __init__(self, genes: Iterable[float] = ()) -> None:
        super().__init__(genes)
        self.fitness = Fitness()


def clone(ind: Individual) -> Individual:
    """Shallow copy of the genes plus the fitness: what ``toolbox.clone`` (a deepcopy) does, ~20x faster."""
    new = Individual(ind)
    if ind.fitness.valid:
        new.fitness.values = ind.fitness.values
    return new


def offspring(population: list[Individual]) -> list[Individual]:
    """One generation of variation (selection, crossover, mutation), drawing from the global ``random``.

    Returns new individuals whose fitness is invalid: the caller re-evaluates every one, as the original did
    (this matters where the fitness is noisy, as in the evolutions).
    """
    children = [clone(i) for i in tools.selTournament(population, len(population), tournsize=TOURNAMENT_SIZE)]
    for a, b in zip(children[::2], children[1::2], strict=False):
        if random.random() < P_CROSSOVER:
            tools.cxUniform(a, b, indpb=CX_INDPB)
    for mutant in children:
        if random.random() < P_MUTATION:
            tools.mutPolynomialBounded(mutant, eta=MUT_ETA, low=0.0, up=1.0, indpb=MUT_INDPB)
    for child in children:
        del child.fitness.values
    return children


@contextlib.contextmanager
def private_random(rng: random.Random) -> Iterator[None]:
    """Let DEAP (which draws from the global :mod:`random`) use ``rng``'s state; restore the caller's."""
    saved = random.getstate()
    random.setstate(rng.getstate())
    try:
        yield
    finally:
        rng.setstate(random.getstate())
        random.setstate(saved)
