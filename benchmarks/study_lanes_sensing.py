"""The lanes engine's sensing loop on its own: with and without ``noalias``, three forms of the lattice term,
at lane counts 16, 32 and 64, spread out and aggregated.

Run: ``python benchmarks/study_lanes_sensing.py`` (about a minute; one thread). Each form is a copy of
stage 1's one-pass sensing of :mod:`swarmkit.sim.loop_lanes` (counts and lattice vectors of every pair of 15
robots in every lane; stage 2 split it into an in-range test and a pass over the pairs in range,
docs/performance.md): ``f64`` as stage 1 had it (three divisions), ``f64, 1 div`` the same term rewritten
with one division, ``f32 pairs`` the pair arithmetic in float32 (positions stay float64: their differences are
rounded to float32, 16 lanes per 512-bit vector instead of 8). Compiled twice, with the engine's options
(``_noalias``, :mod:`swarmkit.sim.lanes`) and without it. Positions uniform in a 20 x 20 m square (0.3
neighbours per robot, as random policies) or a 5 x 5 m one (4 neighbours, an aggregate); ns per robot-step,
best of 3 x 4000 calls. docs/performance.md, "The lanes engine", has a measured table.
"""

from __future__ import annotations

import math
import time

import numba as nb
import numpy as np

from swarmkit.sim import kernels as K
from swarmkit.sim.lanes import CORE_OPTIONS

N_ROBOTS = 15


def _gain3(d):
    z = K.K_A * d
    e = 1.0 - z * (1.0 - z * (0.5 - z * (1.0 / 6.0 - z * (1.0 / 24.0))))
    return (1.0 / (1.0 + K._EXP_KAW * e) - K.K_R / d) / d


def _gain1(d):
    z = K.K_A * d
    e = 1.0 - z * (1.0 - z * (0.5 - z * (1.0 / 6.0 - z * (1.0 / 24.0))))
    h = 1.0 + K._EXP_KAW * e
    q = 1.0 / (d * h)
    u = h * q
    return q - K.K_R * u * u


_E32 = np.float32(K._EXP_KAW)
_KA32 = np.float32(K.K_A)
_KR32 = np.float32(K.K_R)
_ONE32 = np.float32(1.0)


def _gain_f32(d):
    """The one-division form in float32 throughout (the series to first order: K_A d < 2e-4)."""
    z = _KA32 * d
    h = _ONE32 + _E32 * (_ONE32 - z)
    q = _ONE32 / (d * h)
    u = h * q
    return q - _KR32 * u * u


def _make(gain, f32: bool, options: dict):
    g = nb.njit(inline="always")(gain)
    ft = np.float32 if f32 else np.float64

    def sense(n, L, X, Y, cnt, lgx, lgy):
        r2 = ft(K.SENSE_RANGE * K.SENSE_RANGE)
        for i in range(n):
            for l in range(L):
                cnt[i, l] = 0
                lgx[i, l] = 0.0
                lgy[i, l] = 0.0
        for i in range(n):
            for j in range(i + 1, n):
                for l in range(L):
                    dx = ft(X[j, l] - X[i, l])
                    dy = ft(Y[j, l] - Y[i, l])
                    d2 = dx * dx + dy * dy
                    m = d2 < r2
                    pos = m & (d2 > ft(0.0))
                    d = ft(math.sqrt(d2 if pos else ft(1.0)))
                    gg = g(d) if pos else ft(0.0)
                    cnt[i, l] += m
                    cnt[j, l] += m
                    lgx[i, l] += gg * dx
                    lgy[i, l] += gg * dy
                    lgx[j, l] -= gg * dx
                    lgy[j, l] -= gg * dy

    return nb.njit(error_model="numpy", _nrt=False, **options)(sense)


def bench(fn, L: int, half: float, f32: bool, rs) -> float:
    n = N_ROBOTS
    X = rs.uniform(-half, half, (n, L))
    Y = rs.uniform(-half, half, (n, L))
    ft = np.float32 if f32 else np.float64
    cnt = np.zeros((n, L), np.int64)
    lgx = np.zeros((n, L), ft)
    lgy = np.zeros((n, L), ft)
    fn(n, L, X, Y, cnt, lgx, lgy)
    best = math.inf
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(4000):
            fn(n, L, X, Y, cnt, lgx, lgy)
        best = min(best, time.perf_counter() - t0)
    return 1e9 * best / 4000 / (n * L)


def main() -> int:
    nb.set_num_threads(1)
    forms = (("f64", _gain3, False), ("f64, 1 div", _gain1, False), ("f32 pairs", _gain_f32, True))
    print("sensing alone, ns per robot-step (15 robots, one thread, best of 3 x 4000 calls)")
    print(
        "| lanes | swarm | "
        + " | ".join(f"{f} {a}" for a in ("noalias", "no noalias") for f, _, _ in forms)
        + " |"
    )
    print("|---|---|" + "---:|" * (2 * len(forms)))
    kernels = {
        (name, alias): _make(gain, f32, CORE_OPTIONS if alias else {})
        for name, gain, f32 in forms
        for alias in (True, False)
    }
    for L in (16, 32, 64):
        for label, half in (("spread (20 m)", 10.0), ("aggregated (5 m)", 2.5)):
            cells = []
            for alias in (True, False):
                for name, _gain, f32 in forms:
                    cells.append(
                        f"{bench(kernels[(name, alias)], L, half, f32, np.random.default_rng(L)):.2f}"
                    )
            print(f"| {L} | {label} | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
