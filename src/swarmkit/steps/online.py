"""Step ``online``: one online-learning experiment (one case, one variant) from S_des to its result files.

Inputs: the case's desired states (``results/<case>/desired.json``, from Model 1: "the robots only need to
estimate Model 2"). Outputs: the F_g(t) table and the NPZ file of :mod:`swarmkit.online.table`.

The method (``exact`` or the paper's ``nelder-mead``) comes, like the variant, from the rule's wildcard:
Fig. 12 draws every method of ``online.methods``; each method's own settings are below.
"""

from __future__ import annotations

import os
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from swarmkit.cases.base import CaseStudy
from swarmkit.optimize.blindspots import DELTA, N_BOOT, QUANTILE
from swarmkit.settings import setting


@dataclass(frozen=True)
class Settings:
    """Settings of one online-learning experiment (the variant comes from the rule's wildcard)."""

    variant: str = setting(
        "local", "local (one model per robot) or shared (one per swarm)", choices=("local", "shared")
    )
    method: str = setting(
        "exact",
        "exact: the exact maximum of F_pr each round; nelder-mead: the paper's few Nelder-Mead iterations",
        choices=("exact", "nelder-mead"),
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
    prior: float = setting(
        2.0,
        "exact: pseudo-decisions of the pooled row added to every action row (0: raw counts)",
        config="online.exact.prior",
        minimum=0,
    )
    active_outside_desired: bool = setting(
        True,
        "exact, one action: the robot acts in every observed state outside S_des (Proposition 1)",
        config="online.exact.active_outside_desired",
    )
    blind_spots: bool = setting(
        True,
        "exact, several actions: keep the starting policy where the model shows no effect of the action",
        config="online.blind_spots.pin",
    )
    delta: float = setting(
        DELTA,
        "blind spots: threshold on the bootstrap upper bound of max_k TV(A_k(s,.), pooled row)",
        config="online.blind_spots.delta",
        minimum=0,
        maximum=1,
    )
    n_boot: int = setting(
        N_BOOT,
        "blind spots: bootstrap resamples of the counted transitions",
        config="online.blind_spots.n_boot",
        minimum=1,
    )
    quantile: float = setting(
        QUANTILE,
        "blind spots: the bootstrap quantile taken as the upper bound",
        config="online.blind_spots.quantile",
        exclusive_minimum=0,
        exclusive_maximum=1,
    )
    seed: int = setting(0, "root seed", config="root_seed", minimum=0)
    threads: int | None = setting(None, "numba threads (default: all cores)")

    def optimiser(self) -> Any:
        """The robots' optimiser this method's settings make (``ExactOnline`` or ``NelderMeadOnline``)."""
        from swarmkit.online.exact import ExactOnline
        from swarmkit.online.nelder_mead import NelderMeadOnline

        if self.method == "exact":
            return ExactOnline(
                prior=self.prior,
                active_outside_desired=self.active_outside_desired,
                blind_spots=self.blind_spots,
                delta=self.delta,
                n_boot=self.n_boot,
                quantile=self.quantile,
            )
        return NelderMeadOnline(iterations=self.iterations, xatol=self.xatol, fatol=self.fatol)


@dataclass(frozen=True)
class Methods:
    """``online.methods`` of the workflow: the optimisers run (one job per method and variant) and drawn."""

    methods: tuple[str, ...] = setting(
        ("exact", "nelder-mead"),
        "the robots' optimisers, each run and drawn in Fig. 12 (exact: the exact maximum of F_pr; "
        "nelder-mead: the paper's few iterations)",
        config="online.methods",
        cli=False,
        choices=("exact", "nelder-mead"),
    )


@dataclass(frozen=True)
class Outputs:
    table: Path
    npz: Path


def run(settings: Settings, case: CaseStudy, desired: str | os.PathLike[str], outputs: Outputs) -> Any:
    """Run the experiment and write its table and NPZ file; returns the :class:`OnlineResult`."""
    from swarmkit.online import run_online
    from swarmkit.online.table import fitness_frame, write_npz, write_table
    from swarmkit.optimize.pagerank import read_desired
    from swarmkit.seeding import rng, step_seed
    from swarmkit.sim.arenas import make_arena
    from swarmkit.sim.case import require_simulable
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
        optimiser=settings.optimiser(),
    )
    meta = {**{k: v for k, v in asdict(settings).items() if k != "threads"}, "case": case.name}
    meta["params"] = dict(case.params)
    meta["desired"] = list(des)
    write_table(outputs.table, fitness_frame(result), meta)
    write_npz(outputs.npz, result, meta)
    return result
