"""A small swarm simulator of its own, in plain numpy: robots on a toroidal grid that should aggregate.

Nothing here is swarmkit's: this stands for "another simulator" (or a lab's robots) whose logs are brought
into swarmkit with ``swarmkit import`` (docs/formats.md, "Importing your own runs").

The world: an ``L x L`` grid that wraps around (a torus), one robot per cell at most. At every step every
robot senses its **local state**, the number of its four neighbouring cells that hold a robot (0..4), and
decides: with probability ``policy[state]`` it *moves* (the one action: it picks one of the four directions
at random and steps there if the cell is free; a blocked move leaves it where it is), otherwise it *stays*.
The robots act one after another in a random order each step. The **global fitness** is the mean cluster
size, ``N / (number of 4-connected clusters)`` (1 when no two robots touch, N when all form one cluster).

A run's log has one row per (step, robot): the state it decided in, the action it took (0 = move, -1 =
stayed), the swarm's fitness after the step's moves, and its position. Every row is a decision, so
``swarmkit import`` counts one transition per robot and step (its state at one step to its state at the
next, under the action it took at the first).
"""

from __future__ import annotations

import numpy as np

N_STATES = 5  # 0..4 occupied neighbouring cells
_DIRS = np.array([(1, 0), (-1, 0), (0, 1), (0, -1)])


def _occupancy(pos: np.ndarray, size: int) -> np.ndarray:
    grid = np.zeros((size, size), dtype=bool)
    grid[pos[:, 0], pos[:, 1]] = True
    return grid


def local_states(pos: np.ndarray, size: int) -> np.ndarray:
    """Each robot's number of occupied 4-neighbour cells (0..4)."""
    grid = _occupancy(pos, size)
    return sum(grid[(pos[:, 0] + dx) % size, (pos[:, 1] + dy) % size] for dx, dy in _DIRS).astype(np.int64)


def mean_cluster_size(pos: np.ndarray, size: int) -> float:
    """N / (number of 4-connected clusters of robots), on the torus."""
    n = len(pos)
    d = np.abs(pos[:, None, :] - pos[None, :, :])
    d = np.minimum(d, size - d)
    adjacent = d.sum(axis=2) == 1
    label = np.arange(n)
    while True:  # each robot takes the smallest label among itself and its neighbours, until stable
        new = np.where(adjacent, label[None, :], n).min(axis=1)
        new = np.minimum(new, label)
        if np.array_equal(new, label):
            break
        label = new
    return n / len(np.unique(label))


def run(policy: np.ndarray, n_robots: int, size: int, steps: int, rng: np.random.Generator, log: bool = True):
    """One run of ``steps`` steps; returns (final fitness, log rows or None).

    ``policy`` is (5,) or (5, 1): the probability of moving in each local state. Log rows are tuples
    ``(time, robot, state, action, fitness, x, y)``, time = step + 1.
    """
    p = np.asarray(policy, dtype=np.float64).reshape(N_STATES)
    cells = rng.choice(size * size, size=n_robots, replace=False)
    pos = np.stack([cells // size, cells % size], axis=1)
    grid = _occupancy(pos, size)
    rows = [] if log else None
    fitness = mean_cluster_size(pos, size)
    for step in range(steps):
        state = local_states(pos, size)
        moves = rng.random(n_robots) < p[state]
        action = np.where(moves, 0, -1)
        for i in rng.permutation(n_robots):
            if not moves[i]:
                continue
            target = (pos[i] + _DIRS[rng.integers(4)]) % size
            if not grid[target[0], target[1]]:
                grid[pos[i, 0], pos[i, 1]] = False
                grid[target[0], target[1]] = True
                pos[i] = target
        fitness = mean_cluster_size(pos, size)
        if rows is not None:
            rows += [
                (
                    float(step + 1),
                    k,
                    int(state[k]),
                    int(action[k]),
                    fitness,
                    float(pos[k, 0]),
                    float(pos[k, 1]),
                )
                for k in range(n_robots)
            ]
    return fitness, rows
