"""Run gridswarm.py with random policies and write its logs as CSV tables in swarmkit's import format.

One table per dataset, as the paper's data (a training set and three validation sets, docs/design.md):
``train`` and ``vs1`` on a 12 x 12 grid, ``vs2`` on a crowded 8 x 8 grid, ``vs3`` on a sparse 16 x 16 grid;
swarm sizes U{6..24}; every run a new random policy (U[0, 1) per state, as the original's data). Columns
(docs/formats.md, "Importing your own runs"): run_id, time, robot, state, action, fitness, x, y.

    python examples/byod/make_data.py OUT_DIR [--train-runs 60] [--vs-runs 20] [--steps 100] [--seed 0]
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import gridswarm
import numpy as np

#: Grid side of each dataset.
GRIDS = {"train": 12, "vs1": 12, "vs2": 8, "vs3": 16}
ROBOTS = (6, 24)
COLUMNS = ["run_id", "time", "robot", "state", "action", "fitness", "x", "y"]


def write_dataset(path: Path, name: str, runs: int, steps: int, seed: int) -> Path:
    rng = np.random.default_rng([seed, list(GRIDS).index(name)])
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as fh:
        out = csv.writer(fh)
        out.writerow(COLUMNS)
        for run_id in range(runs):
            n = int(rng.integers(ROBOTS[0], ROBOTS[1] + 1))
            _, rows = gridswarm.run(rng.random(gridswarm.N_STATES), n, GRIDS[name], steps, rng)
            out.writerows((run_id, *row) for row in rows)
    return path


def main(argv: list[str] | None = None) -> dict[str, Path]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path)
    parser.add_argument("--train-runs", type=int, default=60)
    parser.add_argument("--vs-runs", type=int, default=20)
    parser.add_argument("--steps", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    a = parser.parse_args(argv)
    return {
        name: write_dataset(
            a.out / f"{name}.csv", name, a.train_runs if name == "train" else a.vs_runs, a.steps, a.seed
        )
        for name in GRIDS
    }


if __name__ == "__main__":
    for name, path in main().items():
        print(f"{name}: {path}")
