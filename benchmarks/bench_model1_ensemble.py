"""Benchmark of the batched ensemble training (swarmkit.model1.ensemble) against one network at a time.

E1 C's shape (30 states, 100 hidden units, Table 1's lr 1e-6, batch 32, 10 passes per run) on synthetic
   runs of C's length (983 samples): K networks trained one after the other with ``MicroMacroModel.fit``
   and the same K trained together with ``fit_ensemble``. The S_des confidence rule uses K = 15 networks
   per case (``desired.members``); the target is that K together cost at most K/2 single trainings (at
   least twice as fast as one at a time; measured in CPU time of this process, so that other load on the
   machine does not count).

Run: ``python benchmarks/bench_model1_ensemble.py`` (``--runs``, ``--members``).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

TARGET_SPEEDUP = 2.0  # K networks together cost at most K / TARGET_SPEEDUP single trainings


def synthetic_runs(n_runs: int, n_states: int = 30, n_samples: int = 983, seed: int = 0):
    """(run_id, times, P_s, F_g) runs with a drifting random distribution and F_g a noisy function of it."""
    rng = np.random.default_rng(seed)
    w = rng.normal(0, 3, n_states)
    t = np.linspace(0.0, 1.0, n_samples)[:, None]
    runs = []
    for r in range(n_runs):
        logits = rng.normal(0, 1.5, n_states) + rng.normal(0, 2.0, n_states) * t
        p = np.exp(logits - logits.max(axis=1, keepdims=True))
        p /= p.sum(axis=1, keepdims=True)
        runs.append((r, 0.5 * np.arange(1, n_samples + 1), p, np.cumsum(p @ w) / n_samples))
    return runs


def main() -> None:
    from swarmkit.model1.ensemble import fit_ensemble
    from swarmkit.model1.estimator import MicroMacroModel
    from swarmkit.steps.model1 import model1_seed

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=10, help="training runs (C has 500)")
    ap.add_argument("--members", type=int, default=5)
    args = ap.parse_args()
    runs = synthetic_runs(args.runs)
    seeds = [model1_seed(2020, "C", k) for k in range(args.members)]

    def model(seed: int) -> MicroMacroModel:
        return MicroMacroModel.for_case("C", seed=seed, keep_snapshots=False)

    t0 = time.process_time()
    for s in seeds:
        model(s).fit(runs, None)
    one_by_one = time.process_time() - t0
    t0 = time.process_time()
    fit_ensemble([model(s) for s in seeds], runs)
    together = time.process_time() - t0
    single = one_by_one / len(seeds)
    ratio = together / single
    target = len(seeds) / TARGET_SPEEDUP
    steps = args.runs * 10 * -(-983 // 32)
    print(f"E1 {len(seeds)} networks, {steps} Adam steps each ({args.runs} runs of C's length)")
    print(
        f"   one at a time: {one_by_one:.1f} s CPU ({single:.2f} s per network, "
        f"{1e3 * single / steps:.3f} ms/step)"
    )
    print(f"   together:      {together:.1f} s CPU = {ratio:.2f} single trainings (target <= {target:.1f})")
    print(f"   ratio to target {ratio / target:.2f}: {'met' if ratio <= target else 'NOT met'}")


if __name__ == "__main__":
    main()
