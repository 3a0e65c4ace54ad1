"""Fitness by simulation: the evolution's individuals as runs of the engine, seeded by the run planner.

Simulation ``j`` of an evolution (a global counter over generations, individuals and reruns) is run ``j`` of
the dataset ``evolution/<variant>/<rep>`` of the seeding contract (:mod:`swarmkit.sim.plan`): its swarm size
comes from its ``swarm_size`` stream, its arena from its ``arena`` stream. Every individual of a generation
is simulated in one engine call (both cores).

The hybrid's runs need more than fitness: Model 2's transition counts, and Model 1's samples (P_s, F_g at the
log instants) with the states observed. By default these come from the engine's per-sample state histogram
(``Batch(state_hist=True)``: robots per state at each log instant, no per-robot log), which gives the very
samples that :func:`swarmkit.data.samples.state_fractions` derives from a log (tested), for less time and
memory; ``samples_from="log"`` keeps the logged path (the tests' and the benchmark's reference).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pyarrow as pa

from swarmkit.cases.base import CaseStudy
from swarmkit.data.samples import RunSamples, state_fractions
from swarmkit.evolution.settings import EvolutionSettings
from swarmkit.optimize.pagerank import decode_genome
from swarmkit.sim.plan import ArenaSource, plan


@dataclass
class Evaluation:
    """Fitness of some individuals and, when the hybrid asked for them, what their simulations produced."""

    fitness: np.ndarray  # (n_individuals,) mean F_g(T) over the reruns
    run_fitness: np.ndarray  # (n_individuals, reruns)
    counts: np.ndarray | None  # (n_runs, M + 1, N, N) transition counts
    samples: list[RunSamples] | None  # Model 1's samples, one entry per run (see Simulator.evaluate)
    observed: np.ndarray | None  # (N,) bool, the states held at some logged instant of any run


def batch_samples(result: Any, n_states: int, every: int = 1) -> list[RunSamples]:
    """Model 1's samples of every run of a BatchResult, at every ``every``-th logged instant, by
    :func:`swarmkit.data.samples.state_fractions` (the one definition of P_s) on the batch's log viewed as a
    table: run, time, state, fitness per robot slot (padding slots hold state -1 and count for nothing)."""
    state = np.asarray(result.log_state)[:, every - 1 :: every]
    n_runs, n_samples = state.shape[:2]
    if n_samples == 0:
        return [RunSamples(r, np.zeros(0), np.zeros((0, n_states)), np.zeros(0)) for r in range(n_runs)]
    slots = state.shape[2]
    times = np.asarray(result.log_time, dtype=np.float32)[every - 1 :: every]
    fitness = np.asarray(result.log_fitness, dtype=np.float64)[:, every - 1 :: every]
    log = pa.table(
        {
            "run_id": np.repeat(np.arange(n_runs, dtype=np.int32), n_samples * slots),
            "time": np.tile(np.repeat(times, slots), n_runs),
            "state": state.reshape(-1).astype(np.int8, copy=False),
            "fitness": np.repeat(fitness.reshape(-1), slots),
        }
    )
    return state_fractions(log, n_states)


def histogram_samples(
    hist: np.ndarray, log_time: np.ndarray, log_fitness: np.ndarray, every: int = 1
) -> list[RunSamples]:
    """Model 1's samples of every run from the engine's state histograms ``hist`` (n_runs, samples,
    n_states) and F_g(t), at every ``every``-th log instant: the samples, bit for bit, of
    :func:`batch_samples` on the same runs' log (the same arithmetic as ``state_fractions``: P_s = counts /
    robots with a state, float64; instants where no robot has a state are dropped)."""
    counts = np.asarray(hist)[:, every - 1 :: every].astype(np.float64)
    n_runs, n_samples, n_states = counts.shape
    times = np.asarray(log_time, dtype=np.float32)[every - 1 :: every].astype(np.float64)
    fitness = np.asarray(log_fitness, dtype=np.float64)[:, every - 1 :: every]
    out = []
    for r in range(n_runs):
        totals = counts[r].sum(axis=1)
        keep = totals > 0
        p_s = counts[r][keep] / totals[keep, None]
        out.append(RunSamples(r, times[keep], p_s, fitness[r][keep]))
    return out


def observed_states(result: Any, n_states: int) -> np.ndarray:
    """(N,) bool: the states some robot held at some logged instant of the batch."""
    state = np.asarray(result.log_state).reshape(-1)
    return np.bincount(state[state >= 0].astype(np.int64), minlength=n_states)[:n_states] > 0


class Simulator:
    """Evaluates individuals by simulation, with run seeds from the evolution's global run counter."""

    def __init__(
        self, case: CaseStudy, settings: EvolutionSettings, *, samples_from: str = "histogram"
    ) -> None:
        if samples_from not in ("histogram", "log"):
            raise ValueError(f"samples_from={samples_from!r}: expected 'histogram' or 'log'")
        self.samples_from = samples_from
        self.case = case
        self.settings = settings
        self.duration = float(settings.duration if settings.duration is not None else case.duration)
        self._arenas = ArenaSource(settings.arena)

    def specs(self, policies: Sequence[np.ndarray], first_run: int) -> list[Any]:
        """RunSpecs for ``reruns`` runs of each policy, run indices ``first_run, first_run + 1, ...``."""
        s = self.settings
        k = s.reruns
        return plan(
            self.case,
            root_seed=s.root_seed,
            dataset=s.dataset,
            run_ids=range(first_run, first_run + len(policies) * k),
            robots=s.robots,
            arenas=self._arenas,
            policy=lambda j: policies[(j - first_run) // k],
        )

    def evaluate(self, genes: np.ndarray, first_run: int, *, models: bool) -> Evaluation:
        """All ``len(genes) x reruns`` simulations in one engine call; with ``models``, their transition
        counts, observed states and Model 1 samples too.

        Model 1's samples are every k-th logged instant of every run, k the smallest stride that gives at
        most ``model1_max_samples`` for the batch (A/B paper scale: every 2 s instead of every 0.5 s):
        samples 0.5 s apart are nearly the same swarm state, and building all of them cost more than the
        network's pass over the ones it uses."""
        from swarmkit.sim.engine import Batch
        from swarmkit.sim.fitness import simulate_fitness

        n, m = self.case.n_states, self.case.n_actions
        policies = [decode_genome(g, n, m) for g in np.atleast_2d(genes)]
        specs = self.specs(policies, first_run)
        trig = self.settings.trig_resync
        if not models or self.samples_from == "histogram":
            fr = simulate_fitness(
                self.case, specs, self.duration, counts=models, state_hist=models, trig_resync=trig
            )
            runs = np.asarray(fr.fitness, dtype=np.float64).reshape(len(policies), self.settings.reruns)
            if not models:
                return Evaluation(runs.mean(axis=1), runs, None, None, None)
            hist = fr.state_hist
            every = max(1, -(-int(np.prod(hist.shape[:2])) // self.settings.model1_max_samples))
            return Evaluation(
                fitness=runs.mean(axis=1),
                run_fitness=runs,
                counts=fr.counts,
                samples=histogram_samples(hist, fr.log_time, fr.log_fitness, every),
                observed=hist.sum(axis=(0, 1), dtype=np.int64)[:n] > 0,
            )
        batch = Batch(self.case, specs, self.duration, log=True, trig_resync=trig)
        batch.advance()
        result = batch.result()
        runs = np.asarray(result.fitness, dtype=np.float64).reshape(len(policies), self.settings.reruns)
        logged = int(np.prod(np.shape(result.log_state)[:2]))
        every = max(1, -(-logged // self.settings.model1_max_samples))
        return Evaluation(
            fitness=runs.mean(axis=1),
            run_fitness=runs,
            counts=np.asarray(result.counts),
            samples=batch_samples(result, n, every),
            observed=observed_states(result, n),
        )


__all__ = ["Evaluation", "Simulator", "batch_samples", "histogram_samples", "observed_states"]
