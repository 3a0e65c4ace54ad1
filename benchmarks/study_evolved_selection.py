"""How much does the evolution's noisy selection cost? Re-evaluate every individual of an evolution's final
population on fresh runs (docs/fidelity.md, "Why evolved B1 ends at 1.88").

Run: ``python benchmarks/study_evolved_selection.py results/B1/evolution/standard_0.ckpt`` (options:
``--case`` (default B1), ``--runs`` fresh runs per individual (100), ``--robots LO-HI`` (10-19, the
evolution's sizes), ``--duration`` (the case's), ``--seed``).

An individual's fitness in the evolution is the mean F_g(T) of 5 runs, and the evolution returns the
individual with the highest such value: a lucky draw wins. This prints, for the final population of the
checkpoint, the fresh-run score of the individual returned, the best fresh-run score in the population, the
population's mean, and how well the 5-run fitness ranks the individuals (Pearson r with the fresh means).
The fresh runs are the engine's real runs (``swarmkit.sim.engine.Batch``), seeded independently of the
evolution (``run_seed(seed, case, "selection-study", i * 1000 + j)``).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from swarmkit.cases import get_case
from swarmkit.evolution.checkpoint import read_checkpoint
from swarmkit.optimize.pagerank import decode_genome
from swarmkit.seeding import run_seed
from swarmkit.sim.arenas import SQUARE20
from swarmkit.sim.engine import Batch, RunSpec


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "checkpoint", help="an evolution checkpoint (results/<case>/evolution/<variant>_<rep>.ckpt)"
    )
    ap.add_argument("--case", default="B1")
    ap.add_argument("--runs", type=int, default=100, help="fresh runs per individual")
    ap.add_argument("--robots", default="10-19", help="swarm sizes LO-HI, uniform per run")
    ap.add_argument("--duration", type=float, default=None, help="simulated time [s] (default: the case's)")
    ap.add_argument("--seed", type=int, default=99)
    args = ap.parse_args()
    case = get_case(args.case)
    lo, hi = (int(x) for x in args.robots.split("-"))
    duration = case.duration if args.duration is None else args.duration
    _, arrays = read_checkpoint(args.checkpoint)
    genes, fitness = arrays["genes"], arrays["fitness"]
    rng = np.random.default_rng(args.seed)
    fresh = np.zeros(len(genes))
    t0 = time.perf_counter()
    for i, g in enumerate(genes):
        policy = decode_genome(g, case.n_states, case.n_actions)
        runs = [
            RunSpec(
                n_robots=int(rng.integers(lo, hi + 1)),
                policy=policy,
                arena=SQUARE20,
                seed=run_seed(args.seed, case.name, "selection-study", i * 1000 + j),
            )
            for j in range(args.runs)
        ]
        batch = Batch(case, runs, duration)
        batch.advance()
        fresh[i] = batch.fitness().mean()
    chosen, best = int(np.argmax(fitness)), int(np.argmax(fresh))
    print(
        f"{args.checkpoint}: {len(genes)} individuals x {args.runs} fresh runs of {args.robots} robots, "
        f"{duration:g} s ({time.perf_counter() - t0:.0f} s)"
    )
    print(
        f"  returned (best evolution fitness, {fitness[chosen]:.3f}): fresh {fresh[chosen]:.3f}, "
        f"rank {int((fresh > fresh[chosen]).sum()) + 1} of {len(genes)} by fresh runs"
    )
    print(f"  best by fresh runs: {fresh[best]:.3f} (its evolution fitness {fitness[best]:.3f})")
    print(f"  population mean: fresh {fresh.mean():.3f}, evolution fitness {fitness.mean():.3f}")
    print(f"  Pearson r (evolution fitness, fresh mean): {np.corrcoef(fitness, fresh)[0, 1]:.3f}")


if __name__ == "__main__":
    main()
