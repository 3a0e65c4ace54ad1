"""Where an evolution stands (what a checkpoint holds) and its logbook.

The initial population is evaluated but not recorded; the logbook has one row per generation 1..G (mean,
std, max, min of the population's fitness), as the original's stats list, plus bookkeeping columns.
"""

from __future__ import annotations

import random
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from swarmkit.cases.base import CaseStudy
from swarmkit.evolution.hybrid import HybridModels
from swarmkit.evolution.settings import EvolutionSettings
from swarmkit.evolution.variation import ga_random, initial_genes, models_rng

#: Columns of the logbook CSV (the contract of ``swarmkit figure evolution``), then extra columns.
LOGBOOK_COLUMNS = ("variant", "seed", "generation", "mean", "std", "max", "min")
LOGBOOK_EXTRA = ("root_seed", "rep", "simulations", "model_based_fitness", "wall_s")


@dataclass
class EvolutionState:
    """Where an evolution stands after ``generation`` generations."""

    settings: EvolutionSettings
    case: str
    generation: int
    genes: np.ndarray  # (P, L)
    fitness: np.ndarray  # (P,)
    logbook: list[dict[str, Any]]
    run_counter: int
    ga_random: random.Random
    models_rng: np.random.Generator
    model_based_index: int = -1  # index of the model-based individual in the population (-1: none yet)
    model_based_info: dict[str, Any] = field(default_factory=dict)
    model_based_policy: np.ndarray | None = None  # (N, M) the latest model-based policy
    models: HybridModels | None = None
    case_params: dict[str, float] = field(default_factory=dict)


@dataclass
class EvolutionResult:
    """The outcome of :func:`swarmkit.evolution.evolve`.

    Attributes:
        logbook: DataFrame with :data:`LOGBOOK_COLUMNS` + :data:`LOGBOOK_EXTRA`, one row per generation.
        best_policy: (N, M) policy of the final population's best individual; best_fitness its fitness.
        state: the final :class:`EvolutionState` (population, models...).
    """

    logbook: pd.DataFrame
    best_policy: np.ndarray
    best_fitness: float
    best_index: int
    state: EvolutionState


def new_state(case: CaseStudy, settings: EvolutionSettings) -> EvolutionState:
    """Generation 0 before its evaluation: the seeded initial population and, for the hybrid, empty models."""
    rnd = ga_random(settings, case.name)
    rng = models_rng(settings, case.name)
    genes = initial_genes(settings.population, case.n_states * case.n_actions, rnd)
    return EvolutionState(
        settings=settings,
        case=case.name,
        generation=0,
        genes=genes,
        fitness=np.full(settings.population, np.nan),
        logbook=[],
        run_counter=0,
        ga_random=rnd,
        models_rng=rng,
        models=HybridModels(case, settings, rng) if settings.variant == "model-based" else None,
        case_params={k: float(v) for k, v in case.params.items()},
    )


def record(state: EvolutionState, wall: float, mb_fitness: float | None) -> None:
    """Append the logbook row of the state's current generation."""
    s = state.settings
    f = state.fitness
    state.logbook.append(
        {
            "variant": s.variant,
            "seed": s.rep,
            "generation": state.generation,
            "mean": float(f.mean()),
            "std": float(f.std()),
            "max": float(f.max()),
            "min": float(f.min()),
            "root_seed": s.root_seed,
            "rep": s.rep,
            "simulations": state.run_counter,
            "model_based_fitness": float("nan") if mb_fitness is None else float(mb_fitness),
            "wall_s": float(wall),
        }
    )


def logbook_frame(rows: Sequence[Mapping[str, Any]]) -> pd.DataFrame:
    """The logbook rows as a DataFrame with :data:`LOGBOOK_COLUMNS` + :data:`LOGBOOK_EXTRA`."""
    cols = [*LOGBOOK_COLUMNS, *LOGBOOK_EXTRA]
    if not rows:
        return pd.DataFrame({c: pd.Series(dtype=object) for c in cols})
    return pd.DataFrame([{c: r.get(c) for c in cols} for r in rows], columns=cols)


__all__ = [
    "LOGBOOK_COLUMNS",
    "LOGBOOK_EXTRA",
    "EvolutionResult",
    "EvolutionState",
    "logbook_frame",
    "new_state",
    "record",
]
