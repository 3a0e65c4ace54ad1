"""The lanes engine against the scalar engine, side by side in one process: ns per robot-step per case, at
random and at PR-based policies, at several lane counts, and where the lanes engine's step time goes.

Run: ``python benchmarks/bench_lanes.py`` (options: ``--cases``, ``--runs``, ``--repeat``, ``--lanes``,
``--train-runs``, ``--policy CASE=FILE``, ``--no-pr``, ``--no-profile``). Default: the four paper cases, 500
runs (one generation of an evolution: 100 individuals x 5 runs), 3 repetitions, lane counts 8, 16, 32, 64.

Conditions (the evolutions', as ``bench_sim.py --evo-only`` and ``bench_phases.py``): one thread, U{10..19}
robots per run, the case's T, square20, ``trig_resync`` 20, fitness only. Each repetition times the scalar
engine and the lanes engine at every lane count (:data:`swarmkit.sim.lanes.LANES_MAX`) on the same runs,
alternately, CPU time of :meth:`Batch.advance` (so a shared machine's load falls on both alike); the figure
is the median over the repetitions. Beside the times: mean F_g(T) of both engines and Welch's t between them
(the engines agree bit for bit except where a robot sums three or more neighbours, whose order differs;
docs/performance.md, "The lanes engine").

The phase table: the lanes kernel's profiling copy (:func:`swarmkit.sim.loop_lanes.profile_lanes`, the same
loop with the time-stamp counter read between phases), at the largest lane count. Its phases: headings;
the in-range test (all pairs, every lane: counts and the partners' bit masks); the pairs in range (per lane,
scalar: lattice terms and the pair hook); wall cells (every lane); controller (begin_step and the
controller on each lane's view); motion & walls (the lane passes and the scalar wall tests); end & items.

The PR-based policy: ``bench_phases.pr_policy`` (500 training runs, Model 2, the paper's S_des, exact).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

import numba
import numpy as np

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from bench_phases import TRIG_RESYNC, _specs, cpu_name, pr_policy, tsc_per_ns  # noqa: E402

PHASES = (
    ("headings", "P_HEAD"),
    ("in-range test (all pairs, lanes)", "P_SWEEP"),
    ("wall cells", "P_CELL"),
    ("pairs in range (lattice, hooks; per lane)", "P_SENSE"),
    ("controller (per lane)", "P_CONTROL"),
    ("motion & walls", "P_MOTION"),
    ("end & items", "P_END"),
)


def time_engine(case, runs, engine: str, lanes_max: int | None = None) -> tuple[float, np.ndarray]:
    """CPU seconds of one :meth:`Batch.advance` over ``runs`` and the final F_g."""
    from swarmkit.sim import lanes
    from swarmkit.sim.engine import Batch

    old = lanes.LANES_MAX
    try:
        if lanes_max is not None:
            lanes.LANES_MAX = lanes_max
        batch = Batch(case, runs, case.duration, log=False, trig_resync=TRIG_RESYNC, engine=engine)
        c0 = time.process_time()
        batch.advance()
        return time.process_time() - c0, batch.fitness()
    finally:
        lanes.LANES_MAX = old


def phase_profile(case, runs, lanes_max: int) -> dict[str, float]:
    """ns per robot-step of each phase of the lanes engine (its profiling copy) on ``runs``, at most
    ``lanes_max`` lanes."""
    from swarmkit.sim import kernels as K
    from swarmkit.sim import lanes
    from swarmkit.sim.compose import kernel
    from swarmkit.sim.engine import Batch

    prof_kernel = kernel(case.controller, case.fitness, profile=True, lanes=True)
    warm = Batch(case, runs[:2], 1.0, log=False, trig_resync=TRIG_RESYNC, engine="lanes")
    prof_kernel.profile_lanes(20, 0, warm._resync, warm._params, warm.arrays, False, *warm._groups,
                              np.zeros(2 * K.N_PROFILE))  # fmt: skip
    old = lanes.LANES_MAX
    lanes.LANES_MAX = lanes_max
    try:
        batch = Batch(case, runs, case.duration, log=False, trig_resync=TRIG_RESYNC, engine="lanes")
    finally:
        lanes.LANES_MAX = old
    prof = np.zeros(2 * K.N_PROFILE)
    prof_kernel.profile_lanes(
        batch.n_steps, 0, batch._resync, batch._params, batch.arrays, False, *batch._groups, prof
    )
    tsc = tsc_per_ns()
    kept = prof[K.P_ROBOT_STEPS]
    out = {label: prof[getattr(K, slot)] / kept / tsc for label, slot in PHASES}
    out["neighbours per robot"] = prof[K.P_NEIGHBOURS] / prof[K.P_ALL_ROBOT_STEPS]
    return out


def welch(a: np.ndarray, b: np.ndarray) -> float:
    se = np.sqrt(a.var(ddof=1) / len(a) + b.var(ddof=1) / len(b))
    return float((b.mean() - a.mean()) / se) if se > 0 else 0.0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", default="A,B1,B2,C")
    parser.add_argument("--runs", type=int, default=500, help="runs per batch (default 500: a generation)")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--lanes", default="8,16,32,64", help="lane counts to time (default 8,16,32,64)")
    parser.add_argument("--train-runs", type=int, default=500, help="training runs of the PR-based policy")
    parser.add_argument("--no-pr", action="store_true", help="random policies only")
    parser.add_argument("--no-profile", action="store_true", help="skip the lanes engine's phase table")
    parser.add_argument("--policy", action="append", default=[], metavar="CASE=FILE")
    args = parser.parse_args()
    numba.set_num_threads(1)
    from swarmkit.cases import get_case
    from swarmkit.policy import read_policy
    from swarmkit.sim.lanes import engine_name

    if engine_name("lanes") != "lanes":
        print("the lanes engine does not run on this numba (it falls back to the scalar engine)")
        return 1
    lane_counts = [int(x) for x in args.lanes.split(",")]
    files = dict(p.split("=", 1) for p in args.policy)
    print(
        f"lanes vs scalar: 1 thread, U{{10..19}} robots, {args.runs} runs, T = the case's, square20, "
        f"trig_resync {TRIG_RESYNC}, fitness only, median of {args.repeat}; {cpu_name()}"
    )
    header = "| case, policy | neighbours | scalar ns | " + " | ".join(f"lanes L {k}" for k in lane_counts)
    rows = [header + " | speed-up (best L) | mean F_g scalar / lanes | Welch t |", ""]
    rows[1] = "|" + "---|" * (header.count("|") + 2)
    profiles = {}
    for name in args.cases.split(","):
        case = get_case(name)
        policies: list[tuple[str, np.ndarray | None]] = [("random", None)]
        if name in files:
            policies.append((files[name], np.asarray(read_policy(files[name], case).matrix)))
        elif not args.no_pr:
            policies.append(("PR", pr_policy(case, args.train_runs)[0]))
        for label, pol in policies:
            runs = _specs(case, args.runs, pol)
            time_engine(case, runs[:2], "scalar")
            for k in lane_counts:
                time_engine(case, runs[:2], "lanes", k)  # compiled outside the timing
            times: dict[str, list[float]] = {}
            fits = {}
            for _ in range(args.repeat):
                t, fits["scalar"] = time_engine(case, runs, "scalar")
                times.setdefault("scalar", []).append(t)
                for k in lane_counts:
                    t, fits[k] = time_engine(case, runs, "lanes", k)
                    times.setdefault(str(k), []).append(t)
            work = sum(r.n_robots for r in runs) * int(round(case.duration * 20))
            ns = {k: 1e9 * statistics.median(v) / work for k, v in times.items()}
            best = min(lane_counts, key=lambda k: ns[str(k)])
            prof = None if args.no_profile else phase_profile(case, runs, max(lane_counts))
            profiles[f"{name} {label}"] = prof
            nb_txt = f"{prof['neighbours per robot']:.2f}" if prof else "-"
            a, b = fits["scalar"], fits[best]
            rows.append(
                f"| {name} {label} | {nb_txt} | {ns['scalar']:.1f} | "
                + " | ".join(f"{ns[str(k)]:.1f}" for k in lane_counts)
                + f" | x{ns['scalar'] / ns[str(best)]:.2f} (L {best}) | {a.mean():.4g} / {b.mean():.4g} | "
                f"{welch(a, b):+.2f} |"
            )
            print(rows[-1], flush=True)
    print("\n".join(rows))
    if not args.no_profile:
        cols = list(profiles)
        print(f"\nthe lanes engine, phase by phase (ns per robot-step, L {max(lane_counts)}):")
        print("| phase | " + " | ".join(cols) + " |")
        print("|---|" + "---:|" * len(cols))
        for label, _slot in PHASES:
            print(f"| {label} | " + " | ".join(f"{profiles[c][label]:.1f}" for c in cols) + " |")
        sums = [f"**{sum(profiles[c][p] for p, _ in PHASES):.1f}**" for c in cols]
        print("| **sum** | " + " | ".join(sums) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
