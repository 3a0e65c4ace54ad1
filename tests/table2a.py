"""The hand-built case-A model of Table 2A, shared by the verification and inspection tests.

s1..s4 are static under :data:`POLICY` (π = 0), s0 reaches only s1 and s2 by moving, s6 and s7 are never
seen: Table 2A's outcomes (P 1 and P 2.2 fail with (0, {3,4,5})).
"""

from __future__ import annotations

import numpy as np

from swarmkit.model2.estimator import TransitionModel

DESIRED = [1, 2, 3, 4, 5]
POLICY = np.array([[1.0, 0, 0, 0, 0, 1.0, 0.5, 0.5]]).T


def counts() -> np.ndarray:
    """Summed counts (action 0, environment) of the Table 2A model."""
    c = np.zeros((2, 8, 8), dtype=np.int64)
    moves = [(0, 0, 10), (0, 1, 5), (0, 2, 1), (1, 0, 3), (1, 2, 2), (2, 1, 2), (2, 3, 1), (3, 2, 1)]
    moves += [(3, 4, 1), (4, 3, 1), (4, 5, 1), (5, 4, 1), (5, 3, 1), (5, 0, 1)]
    env = [(0, 0, 4), (0, 1, 1), (1, 1, 5), (1, 2, 2), (2, 1, 2), (2, 3, 1), (3, 2, 1), (3, 4, 1)]
    env += [(4, 3, 1), (4, 5, 1), (5, 4, 1)]
    for i, j, n in moves:
        c[0, i, j] = n
    for i, j, n in env:
        c[1, i, j] = n
    return c


def model() -> TransitionModel:
    return TransitionModel(case="A").fit(counts())
