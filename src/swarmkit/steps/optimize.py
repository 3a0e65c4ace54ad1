"""The ``optimize`` step (paper Sec. 3.3): Model 2 + S_des -> the policy that maximises the PageRank fitness
F_pr, with the blind-spot states pinned to the training policy (docs/optimisation.md).

Two rules of the workflow call it: ``optimize_policy`` (the configured method, blind spots pinned) and
``optimize_policy_paper`` (the paper's method, for Figs. 7-8: the GA, nothing pinned).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmkit.settings import setting

if TYPE_CHECKING:
    from swarmkit.optimize.optimizer import OptimizationResult

Path_ = str | os.PathLike[str]


@dataclass(frozen=True)
class Settings:
    seed: int = setting(
        0,
        "root seed (the GA's seed is seeding.step_seed(root, case, 'optimize'))",
        config="root_seed",
        minimum=0,
    )
    epsilon: float = setting(
        0.0,
        "lower bound on every policy entry (the paper's Remark; 0: none)",
        config="optimize.epsilon",
        minimum=0,
        maximum=0.125,
    )
    population: int = setting(20, "GA population (the original's)", config="optimize.population", minimum=2)
    generations: int = setting(
        500, "GA generations (the original's)", config="optimize.generations", minimum=1
    )
    method: str = setting(
        "ga",
        "ga: the paper's genetic algorithm; exact: policy iteration on F_pr's MDP",
        config="optimize.method",
        choices=("ga", "exact"),
    )
    blind_spot_delta: float | None = setting(
        None,
        "pin states whose action evidence (bootstrap upper bound of D_s) is below this (None: pin nothing)",
    )
    progress: bool = setting(True, "a progress bar on stderr")


@dataclass(frozen=True)
class BlindSpots:
    """``optimize.blind_spots`` of the workflow: the rule passes ``--blind-spot-delta delta`` when ``pin``."""

    pin: bool = setting(
        True,
        "keep the training policy in the states where Model 2 shows no effect of the action",
        config="optimize.blind_spots.pin",
        cli=False,
    )
    delta: float = setting(
        0.05,
        "threshold on the bootstrap upper bound of max_k TV(A_k(s,.), pooled row)",
        config="optimize.blind_spots.delta",
        cli=False,
        minimum=0,
        maximum=1,
    )


@dataclass(frozen=True)
class Inputs:
    model2: Path_
    desired: Path_
    #: The action-evidence file of the model2 step (needed with ``blind_spot_delta``).
    evidence: Path_ | None = None


@dataclass(frozen=True)
class Outputs:
    #: The policy (YAML).
    policy: Path_
    #: Optional JSON: F_pr before/after and the logbook.
    log: Path_ | None = None


def run(settings: Settings, inputs: Inputs, outputs: Outputs) -> OptimizationResult:
    """Model 2 file + desired-state file -> optimised policy file.

    Everything is read and validated, and the optimisation finished, before anything is written; the policy
    (and the optional log) are written atomically.
    """
    import json

    from swarmkit.atomic import atomic_write_text
    from swarmkit.errors import SwarmkitError
    from swarmkit.model2.estimator import TransitionModel
    from swarmkit.optimize.optimizer import optimize_policy
    from swarmkit.optimize.pagerank import read_desired
    from swarmkit.policy import Policy, write_policy

    s = settings
    model = TransitionModel.load(inputs.model2)
    if model.case is None:
        raise SwarmkitError(f"model file {inputs.model2} names no case; rebuild it with 'swarmkit model2'")
    desired = read_desired(inputs.desired, model.case)
    pinned: list[int] = []
    if s.blind_spot_delta is not None:
        if inputs.evidence is None:
            raise SwarmkitError("a blind-spot threshold needs the action-evidence file (--evidence)")
        from swarmkit.optimize.blindspots import ActionEvidence

        evidence = ActionEvidence.load(inputs.evidence, model.case)
        if evidence.effect.shape != (model.n_states_,):
            raise SwarmkitError(
                f"action-evidence file {inputs.evidence} has {evidence.effect.size} states; the model has "
                f"{model.n_states_}"
            )
        pinned = evidence.blind_spots(s.blind_spot_delta)
    from swarmkit.seeding import step_seed

    result = optimize_policy(
        model,
        desired,
        # The GA's own stream: every case (and every step) gets another seed from the one root seed.
        seed=step_seed(s.seed, model.case, "optimize"),
        population=s.population,
        generations=s.generations,
        epsilon=s.epsilon,
        method=s.method,
        pinned=pinned,
        progress=s.progress,
    )
    policy = Policy(
        model.case,
        result.policy,
        {
            "source": "pagerank-optimised",
            "method": s.method,
            "model2": os.fspath(inputs.model2),
            "desired": [int(d) for d in desired],
            "seed": int(s.seed),
            "ga_seed": result.seed,
            "epsilon": float(s.epsilon),
            "population": s.population,
            "generations": s.generations,
            "unobserved": result.unobserved,
            "blind_spots": result.blind_spots,
            "blind_spot_delta": s.blind_spot_delta,
            "exact_caveats": result.caveats,
            "fpr_initial": result.initial_fitness,
            "fpr_best": result.fitness,
        },
    )
    text = json.dumps(result.summary(), indent=2) + "\n" if outputs.log is not None else None
    write_policy(outputs.policy, policy)
    if outputs.log is not None and text is not None:
        atomic_write_text(outputs.log, text)
    return result
