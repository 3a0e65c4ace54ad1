"""The generation loop: offspring, their evaluation, and for the hybrid the model-based individual.

Each generation (:func:`step`): the original's variation (:func:`swarmkit.evolution.variation.vary`) of the
whole population (no elitism), every offspring evaluated by simulation. For the hybrid, after the offspring
are evaluated: their runs update the models, a model-based policy is optimised on them, evaluated like any
other individual (same reruns, fresh run seeds), its own runs update the models too, and it **replaces the
worst** offspring. So one member of every recorded generation holds the model-based policy, and the
logbook's statistics include it, as the original's did.
"""

from __future__ import annotations

import dataclasses
import os
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from swarmkit.cases.base import CaseStudy
from swarmkit.errors import SwarmkitError
from swarmkit.evolution.checkpoint import check_resumable, read_checkpoint, restore_state, save_checkpoint
from swarmkit.evolution.evaluation import Simulator
from swarmkit.evolution.settings import EvolutionSettings
from swarmkit.evolution.state import (
    EvolutionResult,
    EvolutionState,
    logbook_frame,
    new_state,
    record,
)
from swarmkit.evolution.variation import vary
from swarmkit.optimize.pagerank import decode_genome


def start(state: EvolutionState, sim: Simulator) -> None:
    """Evaluate the initial population (generation 0, not recorded); its runs feed the hybrid's models."""
    ev = sim.evaluate(state.genes, 0, models=state.models is not None)
    state.run_counter = state.genes.shape[0] * state.settings.reruns
    state.fitness = ev.fitness
    if state.models is not None:
        state.models.add(ev)


def step(state: EvolutionState, sim: Simulator) -> None:
    """Advance ``state`` by one generation: offspring, their evaluation, and for the hybrid the models'
    update and the model-based individual in place of the worst offspring."""
    s = state.settings
    t0 = time.perf_counter()
    models = state.models
    offspring = vary(state.genes, state.fitness, state.ga_random)
    ev = sim.evaluate(offspring, state.run_counter, models=models is not None)
    state.run_counter += offspring.shape[0] * s.reruns
    state.genes = offspring
    state.fitness = ev.fitness
    state.generation += 1
    mb_fitness = None
    if models is not None:
        models.add(ev)
        policy, info = models.policy(state.models_rng)
        genome = policy.reshape(1, -1)
        mb = sim.evaluate(genome, state.run_counter, models=True)
        state.run_counter += s.reruns
        models.add(mb)
        worst = int(np.argmin(state.fitness))
        info["replaced_fitness"] = float(state.fitness[worst])
        state.genes[worst] = genome[0]
        state.model_based_policy = policy
        state.fitness[worst] = mb.fitness[0]
        state.model_based_index = worst
        mb_fitness = float(mb.fitness[0])
        state.model_based_info = {**info, "generation": state.generation, "fitness": mb_fitness}
    record(state, time.perf_counter() - t0, mb_fitness)


def evolve(
    case: CaseStudy,
    settings: EvolutionSettings,
    *,
    checkpoint: str | os.PathLike[str] | None = None,
    resume: bool = False,
    progress: bool = True,
    on_generation: Callable[[EvolutionState], None] | None = None,
    on_progress: Callable[[int, int], None] | None = None,
) -> EvolutionResult:
    """Run (or, with ``resume``, continue) an evolution up to ``settings.generations`` generations.

    With ``checkpoint``, the state is written there after every generation (and after the initial
    evaluation); with ``resume`` the evolution continues from that file, whose settings must equal
    ``settings`` except ``generations`` (so an evolution can be extended, as the original's were).
    ``on_generation`` is called with the state after each generation (tests, monitoring);
    ``on_progress`` with (generations done, generations in all) once the initial population is evaluated
    (or the checkpoint read) and after each generation (the job's progress record, ``swarmkit.eta.record``).
    Neither changes the evolution.
    """
    settings.validate()
    if settings.generations is None:
        settings = dataclasses.replace(settings, generations=case.evolution_generations)
    sim = Simulator(case, settings)
    ckpt = Path(checkpoint) if checkpoint is not None else None
    if resume:
        if ckpt is None:
            raise SwarmkitError("resume needs a checkpoint file (--checkpoint FILE)")
        meta, arrays = read_checkpoint(ckpt)
        check_resumable(ckpt, meta, case, settings)
        state = restore_state(ckpt, meta, arrays, case, settings)
        state.settings = settings
    else:
        state = new_state(case, settings)
        start(state, sim)
        if ckpt is not None:
            save_checkpoint(ckpt, state)

    if on_progress is not None:
        on_progress(state.generation, settings.generations)
    bar = None
    if progress and settings.generations > state.generation:
        from tqdm.auto import tqdm

        bar = tqdm(
            total=settings.generations,
            initial=state.generation,
            desc=f"evolve {case.name} {settings.variant}",
            unit="gen",
        )
    while state.generation < settings.generations:
        step(state, sim)
        if ckpt is not None:
            save_checkpoint(ckpt, state)
        if on_generation is not None:
            on_generation(state)
        if on_progress is not None:
            on_progress(state.generation, settings.generations)
        if bar is not None:
            bar.update(1)
            bar.set_postfix(mean=f"{state.logbook[-1]['mean']:.3f}", max=f"{state.logbook[-1]['max']:.3f}")
    if bar is not None:
        bar.close()
    best = int(np.argmax(state.fitness))
    return EvolutionResult(
        logbook=logbook_frame(state.logbook),
        best_policy=decode_genome(state.genes[best], case.n_states, case.n_actions),
        best_fitness=float(state.fitness[best]),
        best_index=best,
        state=state,
    )


__all__ = ["evolve", "start", "step"]
