"""Step ``online``: one online-learning experiment (one case, one variant) from S_des to its result files.

Inputs: the case's desired states (``results/<case>/desired.json``, from Model 1: "the robots only need to
estimate Model 2"). Outputs: the F_g(t) table and the NPZ file of :mod:`swarmkit.online.table`.
"""

from __future__ import annotations

import os
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from swarmkit.cases.base import CaseStudy
from swarmkit.settings import setting


@dataclass(frozen=True)
class Settings:
    """Settings of one online-learning experiment (the variant comes from the rule's wildcard)."""

    variant: str = setting(
        "local", "local (one model per robot) or shared (one per swarm)", choices=("local", "shared")
    )
    runs: int = setting(10, "runs per variant", config="online.runs", minimum=1)
    robots: int = setting(30, "robots per run", config="online.robots", minimum=1)
    duration: float = setting(
        200.0, "simulated time per run [s]", config="online.duration", exclusive_minimum=0
    )
    arena: str = setting("square20", "arena", config="online.arena", choices=("square20", "square10"))
    iterations: int = setting(
        10,
        "Nelder-Mead iterations per optimisation (the original's ITER_MAX)",
        config="online.nelder_mead.iterations",
        minimum=1,
    )
    xatol: float = setting(
        1e-8,
        "Nelder-Mead: stop when the simplex is this small",
        config="online.nelder_mead.xatol",
        minimum=0,
    )
    fatol: float = setting(
        1e-8,
        "Nelder-Mead: ... and its values differ by at most this",
        config="online.nelder_mead.fatol",
        minimum=0,
    )
    seed: int = setting(0, "root seed", config="root_seed", minimum=0)
    threads: int | None = setting(None, "numba threads (default: all cores)")


@dataclass(frozen=True)
class Outputs:
    table: Path
    npz: Path


def run(settings: Settings, case: CaseStudy, desired: str | os.PathLike[str], outputs: Outputs) -> Any:
    """Run the experiment and write its table and NPZ file; returns the :class:`OnlineResult`."""
    from swarmkit.cases._simulable import require_simulable
    from swarmkit.online import run_online
    from swarmkit.online.table import fitness_frame, write_npz, write_table
    from swarmkit.optimize.pagerank import read_desired
    from swarmkit.seeding import rng, step_seed
    from swarmkit.sim.arenas import make_arena
    from swarmkit.sim.threads import set_threads

    require_simulable(case, "online")
    set_threads(settings.threads)
    des = read_desired(desired, case.name)
    arena = make_arena(settings.arena, rng(step_seed(settings.seed, case.name, "online-arena")))
    result = run_online(
        case,
        settings.variant,
        des,
        arena=arena,
        n_runs=settings.runs,
        n_robots=settings.robots,
        duration=settings.duration,
        root_seed=settings.seed,
        iterations=settings.iterations,
        xatol=settings.xatol,
        fatol=settings.fatol,
    )
    meta = {**{k: v for k, v in asdict(settings).items() if k != "threads"}, "case": case.name}
    meta["params"] = dict(case.params)
    meta["desired"] = list(des)
    write_table(outputs.table, fitness_frame(result), meta)
    write_npz(outputs.npz, result, meta)
    return result
