"""Step ``evolve``: one standard or model-based evolution of one case, its logbook and its best policy.

The core is :func:`swarmkit.evolution.evolve`; this module writes its files. Both outputs are written
atomically, and only once the last generation is done (the checkpoint is what survives an interruption).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from swarmkit.cases.base import CaseStudy
from swarmkit.cli_steps import (
    THREADS,
    Arg,
    Call,
    CostCall,
    StepCommand,
    Work,
    arg,
    case_arg,
    log_instants,
    steps_of,
)
from swarmkit.errors import SwarmkitError
from swarmkit.evolution.settings import EvolutionSettings
from swarmkit.settings import setting

if TYPE_CHECKING:  # the engine, pandas and DEAP load when the step runs, not for --help
    import pandas as pd

    from swarmkit.evolution import EvolutionResult

#: The step's settings are the evolution's (one dataclass, one default per setting).
Settings = EvolutionSettings


@dataclass(frozen=True)
class WorkflowSettings:
    """How many evolutions the workflow runs per case, and with how many threads each (paper Fig. 11: 3
    standard and 3 model-based). Not settings of one evolution: only the rules read them.

    One thread per evolution: on ``-j2`` two evolutions then run at once, each core busy all the time; with
    two threads each, the hybrid's serial parts (Model 1's pass, the S_des search, planning the runs) left
    one core idle. The results do not depend on the thread count (tests/test_evolve.py)."""

    standard_reps: int = setting(
        3, "standard evolutions per case", config="evolution.standard_reps", cli=False, minimum=1
    )
    model_based_reps: int = setting(
        3, "hybrid evolutions per case", config="evolution.model_based_reps", cli=False, minimum=0
    )
    threads: int = setting(
        1,
        "threads of each evolution job (results do not depend on them)",
        config="evolution.threads",
        cli=False,
        minimum=1,
    )


@dataclass(frozen=True)
class Inputs:
    """The case (with its parameter overrides) and whether to resume from the outputs' checkpoint."""

    case: CaseStudy = case_arg()
    resume: bool = arg(
        "continue from --checkpoint (same settings; more generations)",
        flag="--resume",
        action="store_true",
        default=False,
    )


@dataclass(frozen=True)
class Outputs:
    """The logbook CSV, the best policy file and the checkpoint (rewritten after every generation)."""

    logbook: Path = arg("logbook CSV (one row per generation)", flag="--out-logbook", type=Path)
    policy: Path = arg("policy file of the final generation's best", flag="--out-policy", type=Path)
    checkpoint: Path | None = arg(
        "checkpoint file, rewritten after every generation", flag="--checkpoint", type=Path, default=None
    )


def write_logbook(path: str | Path, logbook: pd.DataFrame) -> Path:
    """Write the logbook CSV atomically (columns :data:`LOGBOOK_COLUMNS` first)."""
    from swarmkit.atomic import atomic_path
    from swarmkit.evolution import LOGBOOK_COLUMNS

    missing = [c for c in LOGBOOK_COLUMNS if c not in logbook.columns]
    if missing:
        raise SwarmkitError(f"logbook lacks column(s) {', '.join(missing)}")
    cols = [*LOGBOOK_COLUMNS, *[c for c in logbook.columns if c not in LOGBOOK_COLUMNS]]
    with atomic_path(path) as tmp:
        logbook[cols].to_csv(tmp, index=False, float_format="%.17g")
    return Path(path)


def write_best_policy(path: str | Path, case: CaseStudy, result: EvolutionResult) -> Path:
    """The final generation's best individual as a policy file, with where it came from."""
    from swarmkit.policy import Policy, write_policy

    s = result.state.settings
    meta = {
        "source": f"evolution ({s.variant})",
        "variant": s.variant,
        "root_seed": s.root_seed,
        "rep": s.rep,
        "generation": result.state.generation,
        "population": s.population,
        "reruns": s.reruns,
        "robots": list(s.robots),
        "duration": float(s.duration if s.duration is not None else case.duration),
        "arena": s.arena,
        "fitness": result.best_fitness,
        "model_based": bool(result.best_index == result.state.model_based_index),
    }
    write_policy(path, Policy(case.name, result.best_policy, meta))
    return Path(path)


def run(
    settings: Settings,
    inputs: Inputs,
    outputs: Outputs,
    *,
    progress: bool = True,
    on_progress: Callable[[int, int], None] | None = None,
) -> EvolutionResult:
    """Run (or resume) the evolution, then write its logbook and best policy (``on_progress``: see
    :func:`swarmkit.evolution.evolve`)."""
    from swarmkit.evolution import evolve
    from swarmkit.sim.case import require_simulable

    require_simulable(inputs.case, "evolve")
    for name, path in (("--out-logbook", outputs.logbook), ("--out-policy", outputs.policy)):
        if Path(path).is_dir():
            raise SwarmkitError(f"{name} {path} is a folder; expected a file path")
    result = evolve(
        inputs.case,
        settings,
        checkpoint=outputs.checkpoint,
        resume=inputs.resume,
        progress=progress,
        on_progress=on_progress,
    )
    write_logbook(outputs.logbook, result.logbook)
    write_best_policy(outputs.policy, inputs.case, result)
    return result


def _check(args: argparse.Namespace) -> None:
    if args.robots is not None:  # parsed by the setting's parser (swarmkit.sim.plan.parse_robots)
        lo, hi = args.robots
        if not 1 <= lo <= hi:
            raise SwarmkitError(f"--robots {lo}-{hi}: expected 1 <= LO <= HI")


def _call(step: Callable[..., EvolutionResult], c: Call) -> EvolutionResult:
    """The CLI's evolution: its threads, and its progress (a record; without a bar, lines in the log)."""
    from swarmkit.eta.record import generation_reporter
    from swarmkit.sim.threads import set_threads

    set_threads(c.extra["threads"])
    s, case, quiet = c.settings, c.inputs.case, c.extra["no_progress"]
    generations = s.generations if s.generations is not None else case.evolution_generations
    name = f"evolve {case.name} {s.variant} rep {s.rep}"
    record, on_progress = generation_reporter("evolve", name, int(generations), log_lines=quiet)
    with record:
        return step(s, c.inputs, c.outputs, progress=not quiet, on_progress=on_progress)


def _cost(c: CostCall) -> Work:
    """The evaluations' robot-steps: the initial population's, then each generation's (the hybrid's also
    its reruns of the best, its Model 1 passes and its per-generation S_des and optimiser), the later
    generations' growing as the population learns."""
    s = c.settings
    case = c.case()
    generations = s.generations if s.generations is not None else case.evolution_generations
    duration = s.duration if s.duration is not None else case.duration
    runs = s.population * s.reruns
    run_steps = sum(s.robots) / 2 * steps_of(duration)
    if s.variant == "standard":
        return Work(
            {"evolution robot-step": runs * run_steps},
            growing={"evolution robot-step": generations * runs * run_steps},
            growth=s.variant,
        )

    def passed(n_runs: int) -> float:  # Model 1's samples of one pass over n_runs runs
        return min(float(s.model1_max_samples), n_runs * log_instants(duration))

    return Work(
        {"hybrid robot-step": runs * run_steps, "hybrid sample": passed(runs)},
        growing={
            "hybrid robot-step": generations * (runs + s.reruns) * run_steps,
            "hybrid sample": generations * (passed(runs) + passed(s.reruns)),
            "hybrid generation": generations,
        },
        growth=s.variant,
    )


#: ``swarmkit evolve`` (swarmkit.cli_steps).
CLI = StepCommand(
    run,
    Settings,
    Inputs,
    Outputs,
    extra=(
        Arg(THREADS.flags, THREADS.help, type=int),
        Arg(("--no-progress",), "no progress bar on stderr", action="store_true"),
    ),
    call=_call,
    check=_check,
    cost=_cost,
)


__all__ = ["Inputs", "Outputs", "Settings", "WorkflowSettings", "run", "write_best_policy", "write_logbook"]
