"""Benchmarks of the framework's hot paths on B1-shaped transition counts (16 states x 8 actions).

* F_pr: one evaluation of the PageRank fitness through the public ``swarmkit.optimize.pagerank.fpr`` (builds
  H_π and G_π, power iteration, F_pr). Target <= 50 us.
* PR optimisation: ``swarmkit.optimize.optimizer.optimize_policy`` at the paper's budget (population 20, 500
  generations). Target <= 2 s.
* Exact PR optimisation: ``optimize_policy(method="exact")`` (policy iteration, with state 0 pinned as the
  workflow's blind-spot rule does for B1), compared with the GA's F_pr. Target <= 50 ms.

The counts imitate what B1's training data looks like (500 runs of 1..30 robots under random policies): a
robot is alone most of the time (state 0 dominates and mostly transitions to itself at the decision
timer), single-sector states are next, many-neighbour states are rare, so the matrices are sparse with a
strong diagonal; turning rotates the sector pattern in the direction of the yaw rate; the environment
matrix is nearly empty (B1 logs E only for the first update and after wall collisions).

Run: ``python benchmarks/bench_framework.py`` (prints each figure and its ratio to the target);
``--dataset DIR`` measures on the counts of a simulated B1 dataset instead (``swarmkit simulate B1``).
"""

from __future__ import annotations

import statistics
import time

import numpy as np

from swarmkit.controllers.pfsm import YAW_RATES
from swarmkit.model2.estimator import TransitionModel
from swarmkit.optimize.optimizer import optimize_policy
from swarmkit.optimize.pagerank import FprEvaluator, fpr, pagerank_iterations

N, M = 16, 8
YAW = np.array(YAW_RATES)  # rad/s of B1's eight actions
FPR_TARGET_US = 50.0
OPT_TARGET_S = 2.0
EXACT_TARGET_MS = 50.0


def _rotate(s: int, direction: int) -> int:
    """Rotate the 4-bit sector pattern (front 8, left 4, back 2, right 1) by one sector."""
    bits = [(s >> b) & 1 for b in (3, 2, 1, 0)]  # front, left, back, right
    bits = bits[-direction:] + bits[:-direction] if direction else bits
    return sum(bit << b for bit, b in zip(bits, (3, 2, 1, 0), strict=True))


def b1_transition_matrices() -> tuple[np.ndarray, np.ndarray]:
    """Per-action and environment transition probabilities of a B1-like robot (rows = from)."""
    T = np.zeros((M, N, N))
    for k, w in enumerate(YAW):
        for s in range(N):
            occ = [b for b in range(4) if s >> b & 1]
            free = [b for b in range(4) if not s >> b & 1]
            row = np.zeros(N)
            row[s] += 0.85 if s == 0 else 0.35  # timer decision without a change
            for b in free:  # a neighbour enters an empty sector (more likely when already near others)
                row[s | 1 << b] += (0.03 if s == 0 else 0.04) / max(1, len(free)) * 4
            for b in occ:  # a neighbour leaves
                row[s & ~(1 << b)] += 0.12
            if occ:  # turning rotates the pattern, in the direction of the yaw rate
                row[_rotate(s, 1 if w > 0 else -1)] += 0.3 * abs(w)
            T[k, s] = row / row.sum()
    TE = np.zeros((N, N))
    for s in range(N):
        TE[s, s] = 0.7
        TE[s, 0] += 0.3
    return T, TE


def b1_counts(seed: int = 0, n_runs: int = 500) -> np.ndarray:
    """Per-run counts (n_runs, M + 1, N, N) drawn from :func:`b1_transition_matrices`."""
    rng = np.random.default_rng(seed)
    T, TE = b1_transition_matrices()
    popcount = np.array([bin(s).count("1") for s in range(N)])
    visits_per_robot = np.array([60.0, 6.0, 1.5, 0.4, 0.1])[popcount]  # decisions per run of 200 s
    out = np.zeros((n_runs, M + 1, N, N), dtype=np.int64)
    for r in range(n_runs):
        robots = rng.integers(1, 31)
        policy = rng.random((N, M))
        policy /= policy.sum(axis=1, keepdims=True)
        visits = rng.poisson(visits_per_robot * robots * (0.2 + robots / 30))
        for s in range(N):
            per_action = rng.multinomial(visits[s], policy[s])
            for k in range(M):
                if per_action[k]:
                    out[r, k, s] = rng.multinomial(per_action[k], T[k, s])
            n_env = rng.binomial(visits[s], 0.01)
            if n_env:
                out[r, M, s] = rng.multinomial(n_env, TE[s])
    return out


def _times_us(fn, n: int, repeat: int = 7) -> tuple[float, float]:
    """(median, min) over ``repeat`` rounds of the mean time of ``n`` calls, in microseconds.

    The median is the figure compared with the target; the min shows the uncontended cost on a machine that
    other jobs share.
    """
    reps = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        reps.append((time.perf_counter() - t0) / n * 1e6)
    return statistics.median(reps), min(reps)


def main(argv: list[str] | None = None) -> None:
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dataset", default=None, help="a simulated B1 dataset folder (default: synthetic)")
    args = parser.parse_args(argv)
    if args.dataset is None:
        counts = b1_counts()
        source = "B1-shaped synthetic"
    else:
        from swarmkit.data import read_dataset
        from swarmkit.data.samples import count_arrays

        ds = read_dataset(args.dataset)
        if ds.case != "B1":
            raise SystemExit(f"{args.dataset}: a dataset of case {ds.case}; expected B1")
        counts = count_arrays(ds.transitions, N, M, run_ids=ds.run_ids)
        source = f"B1 dataset {args.dataset}"
    model = TransitionModel(case="B1").fit(counts)
    desired = list(range(1, 16))  # the paper's S_des for B1
    density = float((model.A_ > 0).mean())
    diag = float(np.mean([model.A_[k].diagonal()[model.A_[k].sum(1) > 0].mean() for k in range(M)]))
    print(
        f"{source} model: {counts.shape[0]} runs, {int(counts.sum())} transitions, "
        f"A density {density:.2f}, mean diagonal {diag:.2f}, unobserved {model.unobserved}"
    )
    rng = np.random.default_rng(1)
    policies = rng.random((64, N, M))
    policies /= policies.sum(axis=2, keepdims=True)
    its = [pagerank_iterations(model.G(p))[1] for p in policies]
    print(f"power iterations per evaluation: median {statistics.median(its):.0f}, max {max(its)}")

    fpr(policies[0], model, desired)  # compile / load the numba cache
    state = {"i": 0}

    def one_public() -> None:
        state["i"] = (state["i"] + 1) % len(policies)
        fpr(policies[state["i"]], model, desired)

    us, us_min = _times_us(one_public, 2000)
    print(
        f"B1 F_pr eval (fpr(), incl. H_pi and G): {us:.1f} us "
        f"(target <= {FPR_TARGET_US:g} us, ratio {us / FPR_TARGET_US:.2f}); min {us_min:.1f} us"
    )
    cold, _ = _times_us(lambda: FprEvaluator(model, desired)(policies[5]), 500)
    ev = FprEvaluator(model, desired)
    X = rng.random((20, N * M))
    batch, batch_min = _times_us(lambda: ev.genomes(X), 200)
    print(
        f"  first call for a new desired set (evaluator built): {cold:.1f} us; "
        f"GA batch kernel: {batch / 20:.1f} us/genome (min {batch_min / 20:.1f})"
    )

    optimize_policy(model, desired, seed=0, generations=2, method="ga", progress=False)  # warm-up
    times = []
    for seed in range(5):
        t0 = time.perf_counter()
        res = optimize_policy(model, desired, seed=seed, method="ga", progress=False)
        times.append(time.perf_counter() - t0)
    t = statistics.median(times)
    print(
        f"B1 PR optimisation (20 x 500): {t:.2f} s "
        f"(target <= {OPT_TARGET_S:g} s, ratio {t / OPT_TARGET_S:.2f}); min {min(times):.2f} s; "
        f"F_pr {res.initial_fitness:.3f} -> {res.fitness:.3f} (last seed)"
    )
    # where the time goes: the 501 batched evaluations alone
    t0 = time.perf_counter()
    for _ in range(501):
        ev.genomes(X)
    t_eval = time.perf_counter() - t0
    print(f"  of which F_pr evaluations ~{t_eval:.2f} s, DEAP operators and bookkeeping ~{t - t_eval:.2f} s")

    for pinned in ([], [0]):
        optimize_policy(model, desired, seed=0, method="exact", pinned=pinned, progress=False)  # warm-up
        times = []
        for _ in range(20):
            t0 = time.perf_counter()
            ex = optimize_policy(model, desired, seed=0, method="exact", pinned=pinned, progress=False)
            times.append(time.perf_counter() - t0)
        ga = optimize_policy(model, desired, seed=0, pinned=pinned, method="ga", progress=False)
        ms = statistics.median(times) * 1e3
        print(
            f"B1 exact PR optimisation{' (state 0 pinned)' if pinned else ''}: {ms:.1f} ms "
            f"(target <= {EXACT_TARGET_MS:g} ms, ratio {ms / EXACT_TARGET_MS:.2f}); "
            f"min {min(times) * 1e3:.1f} ms; "
            f"F_pr exact {ex.fitness:.4f} vs GA {ga.fitness:.4f} ({100 * ga.fitness / ex.fitness:.1f} %)"
            + (f"; caveats: {ex.caveats}" if ex.caveats else "")
        )


if __name__ == "__main__":
    main()
