"""Why learned populations cost more to simulate: decisions and time per robot-step, random against learned.

Run: ``python benchmarks/bench_decisions.py [--cases A B1 C] [--results results] [--runs 48]``. For each
case, 48 runs of U{10..19} robots over the case's T (evolution conditions: fitness-only, one thread,
trig_resync 20) under random policies and under the PR-optimised policy of a finished run
(``<results>/<case>/policy_pr.yaml``; a case without one is skipped). It prints the CPU nanoseconds per
robot-step and the decisions per robot-step of each (docs/performance.md: B1's aggregating policy decides at
about 43 % of robot-steps, a random one at 1.5 %). The evolutions drift from the first towards the second,
which is why their later generations cost more than ``bench_evolve.py``'s first ones.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

ROBOTS = (10, 19)
TRIG_RESYNC = 20


def measure(case_name: str, policy_file: str | None, n_runs: int) -> dict[str, float]:
    """ns per robot-step (CPU), decisions per robot-step and mean F_g(T) of one batch."""
    import numpy as np

    from swarmkit.cases import get_case
    from swarmkit.policy import read_policy
    from swarmkit.seeding import rng, run_seed, run_streams
    from swarmkit.sim.arenas import square
    from swarmkit.sim.engine import Batch, RunSpec

    case = get_case(case_name)
    arena = square(20.0, "square20")
    fixed = None if policy_file is None else np.asarray(read_policy(policy_file, case).matrix)
    runs = []
    for i in range(n_runs):
        seed = run_seed(2024, case_name, "bench-decisions", i)
        streams = run_streams(seed)
        n = int(rng(streams["swarm_size"]).integers(ROBOTS[0], ROBOTS[1] + 1))
        pol = fixed if fixed is not None else np.asarray(case.random_policy(rng(streams["policy"])))
        runs.append(RunSpec(n, pol, arena, seed))
    Batch(case, runs[:1], 1.0, log=False, trig_resync=TRIG_RESYNC).advance()  # compiled outside the timing
    batch = Batch(case, runs, case.duration, log=False, trig_resync=TRIG_RESYNC)
    c0 = time.process_time()
    batch.advance()
    cpu = time.process_time() - c0
    work = sum(r.n_robots for r in runs) * batch.n_steps
    return {
        "ns": 1e9 * cpu / work,
        "decisions": float(np.sum(batch.n_decisions)) / work,
        "fitness": float(np.mean(batch.fitness())),
    }


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cases", nargs="+", default=["A", "B1", "B2", "C"])
    p.add_argument("--results", default="results", help="a finished run's results folder (its PR policies)")
    p.add_argument("--runs", type=int, default=48)
    args = p.parse_args()
    import numba

    numba.set_num_threads(1)
    for c in args.cases:
        pr = os.path.join(args.results, c, "policy_pr.yaml")
        if not os.path.exists(pr):
            print(f"{c}: no {pr}; skipped")
            continue
        rnd = measure(c, None, args.runs)
        lrn = measure(c, pr, args.runs)
        print(
            f"{c:>2}: random {rnd['ns']:.1f} ns/robot-step, {100 * rnd['decisions']:.1f} % decide "
            f"(F_g {rnd['fitness']:.3g}); PR-optimised {lrn['ns']:.1f} ns/robot-step, "
            f"{100 * lrn['decisions']:.1f} % decide (F_g {lrn['fitness']:.3g}); "
            f"ratio {lrn['ns'] / rnd['ns']:.2f}",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
