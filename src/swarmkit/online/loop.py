"""The online-learning experiment: runs of the batched engine in chunks of one decision period, every robot
of every run re-optimising its policy between chunks on the Model 2 it has counted so far.

Per run: ``n_robots`` robots start from a blank model and the case's initial policy
(:func:`initial_policy`: A 0.5 in every state, B1 uniform rows, as the original's online controllers). The
engine counts every robot's transitions (``Batch(..., robot_counts=True)``); after each period:

- ``local``: robot i's model is its own counts (heterogeneous models and policies);
- ``shared``: every robot's model is the sum of all robots' counts of its run, i.e. the run's counts.
  Each robot still optimises its own policy, warm-started from it; since the robots of a run start from the
  same policy and see the same model at the same moment, their policies stay identical, so the optimisation
  is done once per run and given to every robot (the same result, 30 x less work).

then the method's optimiser maximises F_pr for S_des and the engine takes the new policies at each robot's
next decision: :class:`swarmkit.online.exact.ExactOnline` (the exact maximum, ``online.method: exact``) or
:class:`swarmkit.online.nelder_mead.NelderMeadOnline` (the paper's few Nelder-Mead iterations). A robot whose
model has no action transition yet, or no desired state, keeps its policy. Everything is a function of
(case, variant, seed, settings): the run seeds are ``run_seed(root_seed, case, "online-<variant>", i)``
(the same for both methods, so they are compared on the same arenas and starts), the exact method's
bootstrap draws from ``step_seed(root_seed, case, "online-<variant>-evidence")``, and the optimisation is
thread-independent.
"""

from __future__ import annotations

import time as _time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from swarmkit.cases.base import CaseStudy
from swarmkit.errors import SwarmkitError
from swarmkit.online.exact import ExactOnline
from swarmkit.online.nelder_mead import OPTIMISED, NelderMeadOnline
from swarmkit.seeding import run_seed, step_seed
from swarmkit.sim.engine import STEPS_PER_SECOND, Batch, RunSpec

VARIANTS = ("local", "shared")
Optimiser = ExactOnline | NelderMeadOnline


def initial_policy(case: CaseStudy) -> np.ndarray:
    """The online robots' starting policy: 0.5 per state (one action) or uniform rows (several)."""
    n, m = case.policy_shape
    return np.full((n, m), 0.5 if m == 1 else 1.0 / m)


@dataclass
class OnlineResult:
    """What one online experiment (one case, one variant) produced.

    Attributes:
        time: (T,) log times [s]; fitness: (R, T) F_g(t) of every run.
        policies: (R, n_robots, N, M) each robot's policy at the end.
        counts: (R, K, M + 1, N, N) the models the robots ended with: K = n_robots (local, robot i's own
            counts) or 1 (shared, the run's counts = the sum of its robots').
        opt_time: (P,) times of the optimisation rounds [s]; n_optimised: (R, P) robots whose policy was
            optimised at each round (the others kept theirs: empty model or no desired state yet).
        fpr_before, fpr_after: (R, P) mean F_pr over the optimised robots of a run before/after a round.
        n_pinned: (R, P) mean number of rows the exact method kept fixed (blind spots, and the states
            outside S_des where the robot must act) over the optimised robots; 0 for Nelder-Mead.
        sim_seconds, opt_seconds: wall time spent simulating and optimising (for the benchmark).
    """

    case: str
    variant: str
    method: str
    seeds: list[np.random.SeedSequence]
    time: np.ndarray
    fitness: np.ndarray
    policies: np.ndarray
    counts: np.ndarray
    opt_time: np.ndarray
    n_optimised: np.ndarray
    fpr_before: np.ndarray
    fpr_after: np.ndarray
    n_pinned: np.ndarray
    sim_seconds: float = 0.0
    opt_seconds: float = 0.0


def run_online(
    case: CaseStudy,
    variant: str,
    desired: Sequence[int],
    *,
    arena: Any,
    n_runs: int,
    n_robots: int,
    duration: float,
    root_seed: int,
    optimiser: Optimiser,
) -> OnlineResult:
    """Run ``n_runs`` runs of ``case`` with online learning (``variant`` "local" or "shared"), every round
    optimised by ``optimiser``."""
    if variant not in VARIANTS:
        raise SwarmkitError(f"online variant {variant!r} is not one of {', '.join(VARIANTS)}")
    if n_runs < 1 or n_robots < 1:
        raise SwarmkitError(f"online: runs={n_runs} and robots={n_robots} must both be >= 1")
    if not isinstance(optimiser, Optimiser):
        raise SwarmkitError(f"online: optimiser {optimiser!r} is neither ExactOnline nor NelderMeadOnline")
    method = optimiser.method
    des = np.asarray(sorted(set(int(s) for s in desired)), dtype=np.int64)
    if des.size == 0 or des.min() < 0 or des.max() >= case.n_states:
        raise SwarmkitError(
            f"online: desired states {des.tolist()} must be a non-empty set of state ids in "
            f"0..{case.n_states - 1}"
        )
    pol0 = initial_policy(case)
    evidence = step_seed(root_seed, case.name, f"online-{variant}-evidence")
    seeds = [run_seed(root_seed, case.name, f"online-{variant}", i) for i in range(n_runs)]
    runs = [RunSpec(n_robots=n_robots, policy=pol0, arena=arena, seed=s) for s in seeds]
    batch = Batch(case, runs, duration, log=True, robot_counts=True)
    period = int(case.params["decision_period"])
    policies = np.broadcast_to(pol0, (n_runs, n_robots, *pol0.shape)).copy()
    opt_steps: list[int] = []
    n_opt: list[np.ndarray] = []
    f_before: list[np.ndarray] = []
    f_after: list[np.ndarray] = []
    n_pin: list[np.ndarray] = []
    t_sim = t_opt = 0.0
    while True:
        t0 = _time.perf_counter()
        batch.advance(period)
        t1 = _time.perf_counter()
        t_sim += t1 - t0
        if batch.done:
            break
        if variant == "local":
            rc = batch.robot_counts()[:, :n_robots]
            counts = rc.reshape(-1, *rc.shape[2:])
            tasks = policies.reshape(-1, *pol0.shape)
            model_of = np.arange(n_runs * n_robots)
        else:
            counts = batch.counts()
            tasks = policies[:, 0]
            model_of = np.arange(n_runs)
        new, info = optimiser.optimise(
            counts, model_of, tasks, des, start=pol0, seed=evidence, round_index=len(opt_steps)
        )
        pins = info[:, 4]
        done = info[:, 0] == OPTIMISED
        if variant == "local":
            policies = new.reshape(policies.shape)
            per_run = done.reshape(n_runs, n_robots)
            fb = info[:, 1].reshape(n_runs, n_robots)
            fa = info[:, 2].reshape(n_runs, n_robots)
            npin = pins.reshape(n_runs, n_robots)
        else:
            policies = np.repeat(new[:, None], n_robots, axis=1)
            per_run = np.repeat(done[:, None], n_robots, axis=1)
            fb = np.repeat(info[:, 1][:, None], n_robots, axis=1)
            fa = np.repeat(info[:, 2][:, None], n_robots, axis=1)
            npin = np.repeat(pins[:, None], n_robots, axis=1)
        for r in range(n_runs):
            batch.set_robot_policies(r, policies[r])
        t_opt += _time.perf_counter() - t1
        k = per_run.sum(axis=1)
        opt_steps.append(batch.step)
        n_opt.append(k)
        with np.errstate(invalid="ignore"):
            f_before.append(
                np.where(k > 0, np.nansum(np.where(per_run, fb, 0.0), axis=1) / np.maximum(k, 1), np.nan)
            )
            f_after.append(
                np.where(k > 0, np.nansum(np.where(per_run, fa, 0.0), axis=1) / np.maximum(k, 1), np.nan)
            )
            n_pin.append(np.where(k > 0, np.where(per_run, npin, 0.0).sum(axis=1) / np.maximum(k, 1), 0.0))
    res = batch.result()
    if variant == "local":
        final_counts = batch.robot_counts()[:, :n_robots]
    else:
        final_counts = batch.counts()[:, None]
    n_rounds = len(opt_steps)

    def stack(rows: list[np.ndarray], dtype: Any) -> np.ndarray:
        return np.stack(rows, axis=1).astype(dtype) if rows else np.zeros((n_runs, 0), dtype)

    return OnlineResult(
        case=case.name,
        variant=variant,
        method=method,
        seeds=seeds,
        time=res.log_time,
        fitness=res.log_fitness,
        policies=policies,
        counts=final_counts,
        opt_time=np.asarray(opt_steps, dtype=np.float64)[:n_rounds] / STEPS_PER_SECOND,
        n_optimised=stack(n_opt, np.int64),
        fpr_before=stack(f_before, np.float64),
        fpr_after=stack(f_after, np.float64),
        n_pinned=stack(n_pin, np.float64),
        sim_seconds=t_sim,
        opt_seconds=t_opt,
    )
