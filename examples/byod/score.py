"""Score a policy file back in gridswarm.py against random policies: the final fitness of fresh runs.

The PR-based policy (swarmkit's ``policy_pr.yaml``) runs ``n`` times, and ``n`` random policies (a new one
per run, as in the training data) once each, on the training grid (12 x 12) with 20 robots; both series use
the same ``n`` seeds for the robots' start. Prints mean ± std (ddof 1), n and Welch's t of PR-based against
random, and writes them as JSON.

    python examples/byod/score.py POLICY.yaml [--runs 50] [--steps 100] [--seed 1] [--out score.json]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import gridswarm
import numpy as np

CASE_MODULE = Path(__file__).with_name("byod_case.py")
GRID, ROBOTS = 12, 20


def score(policy: np.ndarray, runs: int, steps: int, seed: int) -> dict[str, object]:
    from swarmkit.evaluate.stats import welch_t

    series: dict[str, list[float]] = {"PR-based": [], "Random": []}
    for j in range(runs):
        start = np.random.default_rng([seed, j])
        series["PR-based"].append(gridswarm.run(policy, ROBOTS, GRID, steps, start, log=False)[0])
        rng = np.random.default_rng([seed, j])  # the same start as the PR-based run; its own policy stream
        random_policy = np.random.default_rng([seed, j, 1]).random(gridswarm.N_STATES)
        series["Random"].append(gridswarm.run(random_policy, ROBOTS, GRID, steps, rng, log=False)[0])
    out: dict[str, object] = {"grid": GRID, "robots": ROBOTS, "steps": steps}
    for name, values in series.items():
        v = np.asarray(values)
        out[name] = {"mean": float(v.mean()), "std": float(v.std(ddof=1)), "n": int(v.size)}
    test = welch_t(series["PR-based"], series["Random"])
    out["welch_t"], out["welch_p"], out["welch_df"] = test.statistic, test.p, test.df
    return out


def main(argv: list[str] | None = None) -> dict[str, object]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("policy", type=Path)
    parser.add_argument("--runs", type=int, default=50)
    parser.add_argument("--steps", type=int, default=100)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", type=Path, default=None)
    a = parser.parse_args(argv)
    from swarmkit.cases import load_case_modules
    from swarmkit.policy import read_policy

    load_case_modules([str(CASE_MODULE)])
    policy = read_policy(a.policy, case="BYOD").matrix[:, 0]
    result = score(policy, a.runs, a.steps, a.seed)
    for name in ("PR-based", "Random"):
        s = result[name]
        print(f"{name:9s} final fitness {s['mean']:.3f} ± {s['std']:.3f} (n = {s['n']})")
    print(f"Welch's t (PR-based vs Random) = {result['welch_t']:.2f}, p = {result['welch_p']:.2g}")
    print("PR-based policy: P(move | s neighbours) = " + ", ".join(f"{p:.2f}" for p in policy))
    result["policy"] = [float(p) for p in policy]
    if a.out is not None:
        a.out.write_text(json.dumps(result, indent=1) + "\n", encoding="utf-8")
    return result


if __name__ == "__main__":
    main()
