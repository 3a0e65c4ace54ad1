"""Standard evolution and the model-based hybrid evolution (paper sections "Swarm performance evaluation of
optimized policy" and "Hybrid approach with an evolutionary algorithm"; Fig. 11).

**Standard evolution** is the original's ``main_evolve.py`` (docs/fidelity.md): a DEAP genetic algorithm over
policy genomes (N·M genes in [0, 1], reshaped row-major to (N, M), rows normalised for a categorical case,
:func:`swarmkit.optimize.pagerank.decode_genome`). An individual's fitness is the mean final F_g(T) of
``reruns`` (5) simulations with swarm sizes U{10..19} in ``square20`` for T = the case's duration. The
operators are the original's: tournament of 3, ``cxUniform(indpb=0.1)`` on consecutive pairs with probability
0.5, ``mutPolynomialBounded(eta=0.1, low=0, up=1, indpb=0.1)`` with probability 0.2, every offspring
re-evaluated each generation (the fitness is noisy), the whole population replaced (no elitism).

**Model-based hybrid** is the original's ``main_mbe.py`` with two defects fixed (the model-based individual
replaces the worst offspring, not the last; its own runs feed the models too) and one change of method (its
PageRank optimiser is the exact one by default, and Model 1 is trained by ``partial_fit``): see
docs/fidelity.md.

Modules, one job each:

- :mod:`~swarmkit.evolution.settings`: :class:`EvolutionSettings` (the only defaults);
- :mod:`~swarmkit.evolution.variation`: the GA's operators and the evolution's seeds;
- :mod:`~swarmkit.evolution.evaluation`: fitness by simulation, runs planned by :mod:`swarmkit.sim.plan`;
- :mod:`~swarmkit.evolution.hybrid`: the hybrid's models (Model 1 and Model 2 updated by ``partial_fit``);
- :mod:`~swarmkit.evolution.state`: the state and the logbook;
- :mod:`~swarmkit.evolution.checkpoint`: checkpoints (zip of JSON + ``.npy``, no pickle);
- :mod:`~swarmkit.evolution.loop`: :func:`step` and :func:`evolve`.

The ``evolve`` step's files (logbook CSV, best policy) are written by :mod:`swarmkit.steps.evolve`.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

#: Where each public name lives. Loaded on first use (PEP 562): ``swarmkit.evolution.settings`` is read by
#: the CLI and the workflow for the defaults, and must not bring numba, pandas and the engine with it.
_EXPORTS = {
    "read_checkpoint": "checkpoint",
    "save_checkpoint": "checkpoint",
    "Evaluation": "evaluation",
    "Simulator": "evaluation",
    "batch_samples": "evaluation",
    "HybridModels": "hybrid",
    "evolve": "loop",
    "start": "loop",
    "step": "loop",
    "VARIANTS": "settings",
    "EvolutionSettings": "settings",
    "LOGBOOK_COLUMNS": "state",
    "LOGBOOK_EXTRA": "state",
    "EvolutionResult": "state",
    "EvolutionState": "state",
    "new_state": "state",
    "initial_genes": "variation",
    "vary": "variation",
}

if TYPE_CHECKING:
    from swarmkit.evolution.checkpoint import read_checkpoint, save_checkpoint
    from swarmkit.evolution.evaluation import Evaluation, Simulator, batch_samples
    from swarmkit.evolution.hybrid import HybridModels
    from swarmkit.evolution.loop import evolve, start, step
    from swarmkit.evolution.settings import VARIANTS, EvolutionSettings
    from swarmkit.evolution.state import (
        LOGBOOK_COLUMNS,
        LOGBOOK_EXTRA,
        EvolutionResult,
        EvolutionState,
        new_state,
    )
    from swarmkit.evolution.variation import initial_genes, vary


def __getattr__(name: str) -> Any:
    if name not in _EXPORTS:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{_EXPORTS[name]}"), name)
    globals()[name] = value
    return value


__all__ = [
    "LOGBOOK_COLUMNS",
    "LOGBOOK_EXTRA",
    "VARIANTS",
    "Evaluation",
    "EvolutionResult",
    "EvolutionSettings",
    "EvolutionState",
    "HybridModels",
    "Simulator",
    "batch_samples",
    "evolve",
    "initial_genes",
    "new_state",
    "read_checkpoint",
    "save_checkpoint",
    "start",
    "step",
    "vary",
]
