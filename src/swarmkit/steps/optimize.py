"""The ``optimize`` step (paper Sec. 3.3): Model 2 + S_des -> the policy that maximises the PageRank fitness
F_pr, with the blind-spot states pinned to the training policy (docs/optimisation.md).

Two rules of the workflow call it: ``optimize_policy`` (the configured method, blind spots pinned) and
``optimize_policy_paper`` (the paper's method, for Figs. 7-8: the GA, nothing pinned).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmkit.cli_steps import Arg, Call, StepCommand, arg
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
    model2: Path_ = arg("Model 2 file written by 'swarmkit model2'", flag="--model2")
    desired: Path_ = arg("desired-state file (JSON with 'case' and 'desired')", flag="--desired")
    #: The action-evidence file of the model2 step (needed with ``blind_spot_delta``).
    evidence: Path_ | None = arg(
        "action-evidence file from 'swarmkit model2 --evidence-out'", flag="--evidence", default=None
    )


@dataclass(frozen=True)
class Outputs:
    policy: Path_ = arg("output policy file (YAML)", flag="--out")
    log: Path_ | None = arg(
        "optional JSON file: F_pr before/after and the logbook", flag="--log", default=None
    )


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


def _report(result: OptimizationResult, c: Call) -> str:
    pinned = f"; blind spots pinned: {result.blind_spots}" if result.blind_spots else ""
    return (
        f"optimize ({result.method}): case {result.case}, F_pr {result.initial_fitness:.6g} (training policy)"
        f" -> {result.fitness:.6g}{pinned}"
    )


#: ``swarmkit optimize`` (swarmkit.cli_steps). The seed stays a required option: a policy file records it.
CLI = StepCommand(
    run,
    Settings,
    Inputs,
    Outputs,
    skip=("seed",),
    extra=(
        Arg(("--seed",), "root seed (the GA's: step_seed(root, case, 'optimize'))", type=int, required=True),
    ),
    report=_report,
)
