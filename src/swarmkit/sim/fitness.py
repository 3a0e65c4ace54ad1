"""The engine's fitness-only path: runs whose per-robot logs nobody reads (evolution, benchmarks).

Why: the standard evolution and the benchmarks read F_g(T) (benchmarks: the F_g(t) curve), and the hybrid's
Model 2 reads the transition counts; a full :class:`swarmkit.sim.engine.BatchResult` also allocates and
fills x, y, heading and state of every robot every 0.5 s. :func:`simulate_fitness` keeps only what the caller
asks for. The kernel runs the same code either way (the robot log is skipped when its arrays are empty), so
the values are those of :func:`swarmkit.sim.engine.simulate` for the same runs, bit for bit.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from swarmkit.sim.case import CaseStudy
from swarmkit.sim.engine import STEPS_PER_SECOND, Batch, RunSpec


@dataclass
class FitnessResult:
    """What a fitness-only batch produced.

    ``fitness`` is F_g(T) per run (n / clusters, or the nest level's change); ``log_time``/``log_fitness``
    (the F_g(t) curve at the log times of a BatchResult, every 0.5 s) are None unless asked for, as is
    ``counts`` (int64 (n_runs, n_actions + 1, n_states, n_states), C[from, to], Model 2's input) and
    ``state_hist`` (int32 (n_runs, samples, n_states), robots per state at the log times: Model 1's input;
    it comes with F_g(t)).
    """

    case: str
    duration: float
    n_robots: np.ndarray
    fitness: np.ndarray
    n_decisions: np.ndarray
    log_time: np.ndarray | None = None
    log_fitness: np.ndarray | None = None
    counts: np.ndarray | None = None
    state_hist: np.ndarray | None = None


def fitness_result(batch: Batch, *, counts: bool = False) -> FitnessResult:
    """A batch's fitness-only results so far: F_g now, F_g(t) and the state histogram if it records them,
    counts if asked."""
    curve = batch.fitness_log()
    return FitnessResult(
        case=batch.case.name,
        duration=batch.step / STEPS_PER_SECOND if not batch.done else batch.duration,
        n_robots=batch.n_robots,
        fitness=batch.fitness(),
        n_decisions=batch.n_decisions,
        log_time=None if curve is None else curve[0],
        log_fitness=None if curve is None else curve[1],
        counts=batch.counts() if counts else None,
        state_hist=batch.state_histogram() if batch.has_state_hist else None,
    )


def simulate_fitness(
    case: CaseStudy,
    runs: Sequence[RunSpec],
    duration: float,
    *,
    fitness_log: bool = False,
    counts: bool = False,
    state_hist: bool = False,
    trig_resync: int | None = None,
) -> FitnessResult:
    """Run a whole batch to the end without per-robot logs: F_g(T) per run, and on request F_g(t)
    (``fitness_log``), the transition counts (``counts``) and the robots per state at the log times with
    F_g(t) (``state_hist``). ``trig_resync``: see :class:`swarmkit.sim.engine.Batch` (None: the exact path,
    bit-identical to the full log's)."""
    batch = Batch(
        case,
        runs,
        duration,
        log=False,
        fitness_log=fitness_log,
        state_hist=state_hist,
        trig_resync=trig_resync,
    )
    batch.advance()
    return fitness_result(batch, counts=counts)
