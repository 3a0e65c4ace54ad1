"""Can the model tell which blind spots to pin? The statistics docs/optimisation.md § 2 measured, rerun on a
finished workflow's results.

For each one-step blind spot of a case (the action evidence's D_s bound below δ), it prints:

- the share of what optimising F_pr gains that the state's choice is worth,
  ``c_s = (F* − F*_s) / (F* − F_0)`` (F* the exact optimum, F*_s the optimum with s pinned to the training
  row, F_0 the training policy's F_pr), with a bootstrap interval over the training runs;
- the between-run slope: the training runs' final F_g regressed on the run's own random probability of the
  optimiser's action in s (and on the swarm size), with a bootstrap interval. The random policies are drawn
  independently per state, so this is a randomised experiment on the long-run effect of that choice, under
  random behaviour in the other states;
- with ``--policies``, the check's own verdict as recorded in the workflow's ``policy_pr.yaml``.

Neither statistic separates the blind spots whose pin the PR-based policy needs (B1's and B2's state 0)
from those whose pin costs a task its score (the suite's Disp and Photo): that is why the workflow asks
fresh runs (``swarmkit check-blind-spots``). Usage, after ``snakemake -j2 standalone`` (and the suite):

    python benchmarks/study_blind_spots.py --results results --cases B1 B2
    python benchmarks/study_blind_spots.py --results results --cases Disp Photo Pairs \\
        --case-module examples/dispersion/swarmkit_dispersion.py ...
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np


def gain_share(counts: np.ndarray, desired: list[int], state: int, init: np.ndarray) -> float:
    """``c_s`` of one state under Model 2 fitted to summed ``counts`` (M + 1, N, N)."""
    from swarmkit.model2.estimator import TransitionModel
    from swarmkit.optimize.mdp import optimize_exact
    from swarmkit.optimize.pagerank import fpr

    model = TransitionModel().fit(counts[None])
    start = fpr(init, model, desired)
    best = optimize_exact(model, desired).fitness
    pinned = optimize_exact(model, desired, pinned={state: init[state]}).fitness
    return (best - pinned) / (best - start) if best > start else 0.0


def study(results: Path, case: str, n_boot: int, seed: int) -> list[str]:
    from swarmkit.data import read_dataset
    from swarmkit.data.samples import count_arrays
    from swarmkit.model2.estimator import TransitionModel, mean_random_policy
    from swarmkit.optimize.blindspots import DELTA, ActionEvidence
    from swarmkit.optimize.mdp import optimize_exact

    model = TransitionModel.load(results / case / "model2" / "model2.json")
    evidence = ActionEvidence.load(results / case / "model2" / "action_evidence.json")
    desired = json.loads((results / case / "desired.json").read_text())["desired"]
    ds = read_dataset(results / case / "data" / "train")
    n, m = model.n_states_, model.n_actions_
    counts = count_arrays(ds.transitions, n, m, run_ids=ds.run_ids).astype(np.float64)
    init = mean_random_policy(n, m)
    best = optimize_exact(model, desired).policy
    policies = ds.policies(m)
    final = ds.runs["fitness"].to_numpy()
    robots = ds.runs["n_robots"].to_numpy().astype(np.float64)
    rng = np.random.default_rng(seed)
    n_runs = counts.shape[0]
    lines = []
    for s in evidence.blind_spots(DELTA):
        t0 = time.perf_counter()
        point = gain_share(counts.sum(axis=0), desired, s, init)
        boots = []
        for _ in range(n_boot):
            w = rng.multinomial(n_runs, np.full(n_runs, 1.0 / n_runs)).astype(np.float64)
            boots.append(gain_share(np.tensordot(w, counts, axes=1), desired, s, init))
        lo, hi = np.quantile(boots, [0.05, 0.95])
        action = int(np.argmax(best[s]))
        x = np.column_stack([np.ones(n_runs), policies[:, s, action], robots])
        slope = float(np.linalg.lstsq(x, final, rcond=None)[0][1])
        slopes = []
        for _ in range(n_boot):
            i = rng.integers(0, n_runs, n_runs)
            slopes.append(float(np.linalg.lstsq(x[i], final[i], rcond=None)[0][1]))
        s_lo, s_hi = np.quantile(slopes, [0.05, 0.95])
        line = (
            f"{case} state {s}: D_s bound {evidence.upper[s]:.3f}; share of the optimised gain {point:.3f} "
            f"[{lo:.3f}, {hi:.3f}]; between-run slope of F_g(T) on P(action {action} | s) {slope:+.3f} "
            f"[{s_lo:+.3f}, {s_hi:+.3f}] ({n_runs} runs, {n_boot} resamples,"
            f" {time.perf_counter() - t0:.0f} s)"
        )
        policy_file = results / case / "policy_pr.yaml"
        if policy_file.exists():
            import yaml

            check = yaml.safe_load(policy_file.read_text())["metadata"].get("blind_spot_check")
            if check and "paired_t" in check:
                line += (
                    f"; the check: pinned {check['pinned']['mean']:.3f}, nothing pinned "
                    f"{check['unpinned']['mean']:.3f}, paired t {check['paired_t']:.2f} -> {check['chosen']}"
                )
        lines.append(line)
    return lines or [f"{case}: no one-step blind spot"]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--results", type=Path, default=Path("results"), help="a finished workflow's results/")
    p.add_argument("--cases", nargs="+", required=True)
    p.add_argument("--case-module", action="append", default=[], help="a case module's path (repeatable)")
    p.add_argument("--boot", type=int, default=200, help="bootstrap resamples (default 200)")
    p.add_argument("--seed", type=int, default=0)
    a = p.parse_args(argv)
    from swarmkit.cases import load_case_modules

    load_case_modules(a.case_module)
    for case in a.cases:
        for line in study(a.results, case, a.boot, a.seed):
            print(line, flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
