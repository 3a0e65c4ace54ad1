"""Benchmark of online learning (swarmkit.online): the paper's four experiments and the optimiser's cost.

Run: ``python benchmarks/bench_online.py`` (options: ``--method exact|nelder-mead|both``, ``--runs``,
``--robots``, ``--duration``, ``--threads``, ``--scipy``, ``--desired-A``, ``--desired-B1``).

Experiments: per method (default both), cases A and B1 x local and shared models, 10 runs of 30 robots,
200 s, square20, from blank models (the paper's Fig. 12 set-up), run one after the other in this process with
``--threads`` numba threads (default 2); every other setting is the online step's default
(:class:`swarmkit.steps.online.Settings`). A first, short run of every case and variant compiles (or loads
from the numba cache) every kernel; its time is reported apart as "warm-up". Per experiment: wall time, of
which simulation (:meth:`Batch.advance`) and optimisation (every robot's optimisation plus handing the
policies to the engine). Target, per method: the four together <= 60 s wall on 2 cores.

The paper's claims, from the same runs: F_g averaged over the first 50 s and over the last 50 s of each run
(mean +- sample std over the runs, and Welch's t of last against first), per variant; for A, shared better
than local.

``--scipy``: the same optimisation tasks (one round of every robot of every run, taken at t = 100 s of an A
and a B1 local run) through ``scipy.optimize.minimize(method="Nelder-Mead", adaptive=True)`` in a Python
loop, against the compiled optimiser on one thread: the measured reason for compiling it.

S_des defaults to what our Model 1 gives at paper scale (docs/reproduction.md): A {1..5}, B1 {1..15}.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace

import numba
import numpy as np

from swarmkit.cases import get_case
from swarmkit.online import run_online
from swarmkit.sim.arenas import SQUARE20
from swarmkit.steps.online import Settings


def welch_t(a: np.ndarray, b: np.ndarray) -> float:
    """Welch's t of mean(a) - mean(b)."""
    se = np.sqrt(a.var(ddof=1) / a.size + b.var(ddof=1) / b.size)
    return float((a.mean() - b.mean()) / se) if se > 0 else float("inf")


def _ints(text: str) -> list[int]:
    return [int(x) for x in text.split(",") if x.strip()]


def claims(res) -> tuple[np.ndarray, np.ndarray]:
    """Per run: mean F_g over t <= 50 s and over the last 50 s."""
    t = res.time
    first = res.fitness[:, t <= 50.0].mean(axis=1)
    last = res.fitness[:, t > t.max() - 50.0].mean(axis=1)
    return first, last


def scipy_comparison(desired: dict[str, list[int]], args: argparse.Namespace) -> None:
    from scipy.optimize import minimize

    from swarmkit.online import nelder_mead as nm
    from swarmkit.online.loop import initial_policy
    from swarmkit.seeding import run_seed
    from swarmkit.sim.engine import Batch, RunSpec

    numba.set_num_threads(1)
    for name in ("A", "B1"):
        case = get_case(name)
        pol0 = initial_policy(case)
        runs = [
            RunSpec(
                n_robots=args.robots, policy=pol0, arena=SQUARE20, seed=run_seed(1, name, "bench-online", i)
            )
            for i in range(args.runs)
        ]
        b = Batch(case, runs, 100.0, log=False, robot_counts=True)
        b.advance()
        rc = b.robot_counts()
        counts = rc.reshape(-1, *rc.shape[2:]).astype(np.float64)
        pols = np.broadcast_to(pol0, (len(counts), *pol0.shape)).copy()
        des = np.asarray(desired[name])
        nm.optimise_policies(counts[:2], np.arange(2), pols[:2], des, iterations=10, xatol=1e-8, fatol=1e-8)
        t0 = time.perf_counter()
        new, info = nm.optimise_policies(
            counts, np.arange(len(counts)), pols, des, iterations=10, xatol=1e-8, fatol=1e-8
        )
        t_nb = time.perf_counter() - t0
        t0 = time.perf_counter()
        n_sp = 0
        max_diff = 0.0
        for t in range(len(counts)):
            obs_pos = np.empty(case.n_states, np.int64)
            obs, A, E, alpha, d, h = nm._model(counts[t], des, obs_pos)
            if h == 0 or d.size == 0:
                continue
            k, m = len(obs), case.n_actions
            bufs = (np.empty((k, m)), np.empty((k, k)), np.empty(k), np.empty(k))
            x0 = pols[t][obs].ravel()

            def f(x, A=A, E=E, alpha=alpha, d=d, k=k, m=m, bufs=bufs):
                return nm._neg_fpr(np.ascontiguousarray(x), k, m, A, E, alpha, d, *bufs, 1e-8, 5000)

            r = minimize(
                f,
                x0,
                method="Nelder-Mead",
                options={"maxiter": 11, "xatol": 1e-8, "fatol": 1e-8, "adaptive": True},
            )
            max_diff = max(max_diff, abs(-r.fun - info[t, 2]))
            n_sp += 1
        t_sp = time.perf_counter() - t0
        print(
            f"optimiser {name}: {len(counts)} tasks ({n_sp} optimised): "
            f"compiled {t_nb * 1e3:.1f} ms (1 thread), scipy loop {t_sp * 1e3:.0f} ms "
            f"({t_sp / max(t_nb, 1e-9):.0f}x); max |F_pr diff| {max_diff:.2e}"
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=10)
    ap.add_argument("--robots", type=int, default=30)
    ap.add_argument("--duration", type=float, default=200.0)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--seed", type=int, default=2020)
    ap.add_argument("--method", choices=("exact", "nelder-mead", "both"), default="both")
    ap.add_argument("--desired-A", type=_ints, default=[1, 2, 3, 4, 5])
    ap.add_argument("--desired-B1", type=_ints, default=list(range(1, 16)))
    ap.add_argument("--scipy", action="store_true", help="also time scipy's Nelder-Mead on the same tasks")
    args = ap.parse_args()
    desired = {"A": args.desired_A, "B1": args.desired_B1}
    numba.set_num_threads(min(args.threads, numba.config.NUMBA_NUM_THREADS))
    common = {"arena": SQUARE20, "root_seed": args.seed}
    methods = ("exact", "nelder-mead") if args.method == "both" else (args.method,)
    defaults = Settings()

    t0 = time.perf_counter()
    for method in methods:
        for name in ("A", "B1"):
            for variant in ("local", "shared"):
                run_online(
                    get_case(name),
                    variant,
                    desired[name],
                    n_runs=2,
                    n_robots=5,
                    duration=12.0,
                    optimiser=replace(defaults, method=method).optimiser(),
                    **common,
                )
    print(f"warm-up (compile or load the numba cache): {time.perf_counter() - t0:.1f} s")

    for method in methods:
        total = 0.0
        results = {}
        for name in ("A", "B1"):
            for variant in ("local", "shared"):
                t0 = time.perf_counter()
                res = run_online(
                    get_case(name),
                    variant,
                    desired[name],
                    n_runs=args.runs,
                    n_robots=args.robots,
                    duration=args.duration,
                    optimiser=replace(defaults, method=method).optimiser(),
                    **common,
                )
                wall = time.perf_counter() - t0
                total += wall
                results[name, variant] = res
                first, last = claims(res)
                print(
                    f"{method:11} {name:2} {variant:6}: {wall:5.1f} s wall "
                    f"(simulation {res.sim_seconds:4.1f} s, "
                    f"optimisation {res.opt_seconds:4.1f} s); F_g first 50 s {first.mean():.3f} +- "
                    f"{first.std(ddof=1):.3f}, last 50 s {last.mean():.3f} +- {last.std(ddof=1):.3f} "
                    f"(Welch t {welch_t(last, first):.2f}); F_g(T) {res.fitness[:, -1].mean():.3f} +- "
                    f"{res.fitness[:, -1].std(ddof=1):.3f}"
                )
        print(
            f"{method}: total, 4 experiments ({args.runs} runs x {args.robots} robots x {args.duration:g} s, "
            f"{args.threads} threads): {total:.1f} s wall (target <= 60 s: x{total / 60:.2f} of it)"
        )
        la, sa = claims(results["A", "local"])[1], claims(results["A", "shared"])[1]
        print(
            f"{method}: A shared better than local over the last 50 s: {sa.mean() > la.mean()} "
            f"({sa.mean():.3f} vs {la.mean():.3f})"
        )
    if args.scipy:
        scipy_comparison(desired, args)


if __name__ == "__main__":
    main()
