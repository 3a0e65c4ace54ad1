"""Benchmark of the pymunk engine (swarmkit.sim.rigid) against the issue's targets.

Run: ``python benchmarks/bench_rigid.py`` (options: ``--repeat``, ``--vs4-runs``, ``--skip-vs4``).

1. One run, one core: 30 robots, 200 s simulated (4000 steps), logging on, a random policy as the training
   data uses, square20, in this process (no worker processes). Target: <= 1 s per run for every case. The
   figure is the best of ``--repeat`` wall-clock times of :meth:`RigidRun.advance` (set-up reported apart),
   with the CPU time of the same run beside it (on a shared machine the wall clock also counts time the
   process was not running).
2. VS4, two cores: ``simulate_dataset(case, dataset="vs4", n_runs=100, engine="pymunk", threads=2)`` for
   A, B1, B2 and C one after the other (the workflow's settings: square20, random policies, U{1..max}
   robots, the case's T; 2 worker processes), Parquet writing included. Target: <= 5 min for all four.

Printed: each measured figure, its target and the ratio (figure / target; <= 1 meets it), and the load
average before and after (the machine may be shared).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time

ONE_RUN_TARGET_S = 1.0
VS4_TARGET_S = 300.0
CASES = ("A", "B1", "B2", "C")


def one_run(case_name: str, repeat: int) -> tuple[float, float, float]:
    """(best wall s of advance, CPU s of that run, set-up s) of a 30-robot 200 s run."""
    import numpy as np

    from swarmkit.cases import get_case
    from swarmkit.seeding import rng, run_seed, run_streams
    from swarmkit.sim.arenas import square
    from swarmkit.sim.engine import RunSpec
    from swarmkit.sim.rigid import RigidRun

    case = get_case(case_name)
    seq = run_seed(2024, case_name, "bench", 0)
    policy = case.random_policy(rng(run_streams(seq)["policy"]))
    spec = RunSpec(n_robots=30, policy=np.asarray(policy), arena=square(20.0, "square20"), seed=seq)
    RigidRun(case, spec, 1.0).advance()  # load the compiled kernels outside the timing
    best = (float("inf"), 0.0, 0.0)
    for _ in range(repeat):
        t0 = time.perf_counter()
        run = RigidRun(case, spec, 200.0)
        t1 = time.perf_counter()
        c1 = time.process_time()
        run.advance()
        t2 = time.perf_counter()
        c2 = time.process_time()
        if t2 - t1 < best[0]:
            best = (t2 - t1, c2 - c1, t1 - t0)
    return best


def vs4(n_runs: int) -> dict[str, float]:
    from swarmkit.steps.simulate import simulate_dataset

    times = {}
    with tempfile.TemporaryDirectory() as tmp:
        for case in CASES:
            t0 = time.perf_counter()
            simulate_dataset(
                case,
                dataset="vs4",
                n_runs=n_runs,
                engine="pymunk",
                threads=2,
                root_seed=2020,
                out=os.path.join(tmp, case),
                progress=False,
            )
            times[case] = time.perf_counter() - t0
    return times


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--vs4-runs", type=int, default=100)
    ap.add_argument("--skip-vs4", action="store_true")
    args = ap.parse_args()
    print(f"load average before: {os.getloadavg()[0]:.2f} ({os.cpu_count()} CPUs)")
    print("one 30-robot 200 s run under pymunk, one core (target <= 1 s):")
    for case in CASES:
        wall, cpu, setup = one_run(case, args.repeat)
        print(
            f"  {case:<3} {wall:6.3f} s wall ({cpu:.3f} s CPU; set-up {setup * 1000:.0f} ms)"
            f"   ratio to target {wall / ONE_RUN_TARGET_S:.3f}"
        )
    if not args.skip_vs4:
        times = vs4(args.vs4_runs)
        total = sum(times.values())
        scale = 100 / args.vs4_runs
        per = ", ".join(f"{c} {t:.1f} s" for c, t in times.items())
        print(f"VS4 ({args.vs4_runs} runs per case, 2 processes): {per}")
        print(
            f"  all four: {total:.1f} s (x{scale:g} for 100 runs: {total * scale:.1f} s)"
            f"   target <= {VS4_TARGET_S:.0f} s, ratio {total * scale / VS4_TARGET_S:.3f}"
        )
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
