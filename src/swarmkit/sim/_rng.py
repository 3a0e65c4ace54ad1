"""xoshiro256** inside compiled kernels: one generator per run, state in a ``uint64[4]`` array.

Why not numpy's generators: they cannot be called from ``numba.prange`` bodies with a per-run state that
survives between chunks of steps. xoshiro256** (Blackman & Vigna, 2018) is small, fast, well tested, and its
whole state is four integers that the engine stores per run, so a run's random draws depend only on its own
seed (see :func:`swarmkit.seeding.engine_state`), never on the batch, the thread or the chunking.

Every function takes the run's state array and advances it in place.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

_S17 = np.uint64(17)
_S45 = np.uint64(45)
_S7 = np.uint64(7)
_S57 = np.uint64(57)
_S19 = np.uint64(19)
_S11 = np.uint64(11)
_M5 = np.uint64(5)
_M9 = np.uint64(9)
_TWO_PI = 2.0 * math.pi
_INV_2_53 = 1.0 / 9007199254740992.0  # 2**-53


@nb.njit(cache=True, inline="always")
def next_u64(s: np.ndarray) -> np.uint64:
    """The next 64-bit output of xoshiro256** (reference algorithm, state advanced in place)."""
    s0 = s[0]
    s1 = s[1]
    s2 = s[2]
    s3 = s[3]
    x = s1 * _M5
    result = ((x << _S7) | (x >> _S57)) * _M9
    t = s1 << _S17
    s2 ^= s0
    s3 ^= s1
    s1 ^= s2
    s0 ^= s3
    s2 ^= t
    s3 = (s3 << _S45) | (s3 >> _S19)
    s[0] = s0
    s[1] = s1
    s[2] = s2
    s[3] = s3
    return result


@nb.njit(cache=True, inline="always")
def uniform(s: np.ndarray) -> float:
    """A float64 uniform on [0, 1) with 53 random bits."""
    return float(next_u64(s) >> _S11) * _INV_2_53


@nb.njit(cache=True)
def normal(s: np.ndarray) -> float:
    """A standard normal draw (Box-Muller, one output per call: simple and stateless beyond ``s``)."""
    u1 = 1.0 - uniform(s)  # (0, 1]: log is finite
    u2 = uniform(s)
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(_TWO_PI * u2)


@nb.njit(cache=True)
def randint_inclusive(s: np.ndarray, hi: int) -> int:
    """A uniform integer on ``0..hi`` (inclusive); the bias of the float method is below 2**-40 here."""
    k = int(uniform(s) * (hi + 1))
    return hi if k > hi else k


@nb.njit(cache=True, inline="always")
def categorical_row(s: np.ndarray, weights: np.ndarray, i: int, row: int) -> int:
    """:func:`categorical` of ``weights[i, row]`` (a 3-d array), without making the row a view.

    Why: a view is an array object that the compiled kernel reference-counts; this draw runs at most
    decisions (B1's aggregating policies decide at about 40 % of robot-steps). Same draws, bit for bit.
    """
    n = weights.shape[2]
    total = 0.0
    for a in range(n):
        total += weights[i, row, a]
    u = uniform(s) * total
    cum = 0.0
    last = 0
    for a in range(n):
        w = weights[i, row, a]
        if w > 0.0:
            cum += w
            last = a
            if cum > u:
                return a
    return last


@nb.njit(cache=True)
def categorical(s: np.ndarray, weights: np.ndarray) -> int:
    """An index drawn with probability proportional to ``weights`` (non-negative, not all zero).

    A zero-weight index is never returned (strict comparison against the running sum). The draw itself is
    :func:`categorical_row`'s (the kernels' form), on ``weights`` seen as a single row.
    """
    return categorical_row(s, weights.reshape((1, 1, weights.shape[0])), 0, 0)
