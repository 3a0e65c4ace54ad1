"""The sensing's pair loop, five ways, on drifting random positions: which is faster, which keeps the bits.

Run: ``python benchmarks/study_sensing_order.py`` (a minute or two; one thread). A stand-alone copy of the
engine's sensing (:func:`swarmkit.sim.loop.sweep`: counts, lattice vectors, a sector hook as B's) for 10..19
robots over 4000 steps of small random moves, spread out (20 x 20 m) and aggregated (5 x 5 m); CPU ns per
robot-step, best of 5, the ratio to today's sweep and the robot-steps whose results differ from it in any bit:

* sweep (today): the x-sort, then the sweep with its break (the engine's loop);
* sorted copies + sweep / all pairs: the positions gathered in x order into contiguous arrays and the sums
  kept in sorted slots (bit-identical: each robot's terms are added in the same order), with or without break;
* all pairs, no sort: every pair by robot index (issue 35's cheap step): each robot's lattice terms are then
  summed in index order, not in its partners' x order, so a robot with 3+ neighbours changes its last bits;
* all pairs, rank-ordered sums: all pairs by index, each robot's terms re-summed in its partners' x-rank order
  (bit-identical again).

docs/performance.md ("Where a step's time goes, phase by phase") has the figures and what follows.
"""

import math
import time

import numba as nb
import numpy as np

from swarmkit.sim import kernels as K

J = dict(cache=False, error_model="numpy")


@nb.njit(inline="always", **J)
def hook(i, j, dx, dy, cs, sn, sensed):
    f = cs[i] * dx + sn[i] * dy
    l = cs[i] * dy - sn[i] * dx
    sensed[i] |= int(f > abs(l)) * 8 + 4 * int(l > abs(f)) + 2 * int(-f > abs(l)) + int(-l > abs(f))
    f = cs[j] * -dx + sn[j] * -dy
    l = cs[j] * -dy - sn[j] * -dx
    sensed[j] |= int(f > abs(l)) * 8 + 4 * int(l > abs(f)) + 2 * int(-f > abs(l)) + int(-l > abs(f))


@nb.njit(inline="always", **J)
def finish(n, cnt, lgx, lgy):
    for i in range(n):
        if cnt[i] > 0:
            f = 1.0 + 1.0 / cnt[i]
            lgx[i] *= f
            lgy[i] *= f


@nb.njit(inline="always", **J)
def v0(x, y, cs, sn, n, cnt, lgx, lgy, sensed, order, xs, ys, ax, ay):
    r2 = K.SENSE_RANGE * K.SENSE_RANGE
    K.sort_by_x(x, n, order)
    for i in range(n):
        cnt[i] = 0
        lgx[i] = 0.0
        lgy[i] = 0.0
        sensed[i] = 0
    for p in range(n):
        i = order[p]
        xi = x[i]
        yi = y[i]
        for q in range(p + 1, n):
            j = order[q]
            dx = x[j] - xi
            if dx >= K.SENSE_RANGE:
                break
            dy = y[j] - yi
            d2 = dx * dx + dy * dy
            if d2 < r2:
                cnt[i] += 1
                cnt[j] += 1
                if d2 > 0.0:
                    d = math.sqrt(d2)
                    g = K.lattice_gain(d) / d
                    gx = g * dx
                    gy = g * dy
                    lgx[i] += gx
                    lgy[i] += gy
                    lgx[j] -= gx
                    lgy[j] -= gy
                hook(i, j, dx, dy, cs, sn, sensed)
    finish(n, cnt, lgx, lgy)


@nb.njit(inline="always", **J)
def v1(x, y, cs, sn, n, cnt, lgx, lgy, sensed, order, xs, ys, ax, ay, brk):
    # sort kept; sorted contiguous copies; sums in sorted slots, scattered at the end
    r2 = K.SENSE_RANGE * K.SENSE_RANGE
    K.sort_by_x(x, n, order)
    for p in range(n):
        i = order[p]
        xs[p] = x[i]
        ys[p] = y[i]
        ax[p] = 0.0
        ay[p] = 0.0
        cnt[i] = 0
        sensed[i] = 0
    for p in range(n):
        xi = xs[p]
        yi = ys[p]
        for q in range(p + 1, n):
            dx = xs[q] - xi
            if brk and dx >= K.SENSE_RANGE:
                break
            dy = ys[q] - yi
            d2 = dx * dx + dy * dy
            if d2 < r2:
                i = order[p]
                j = order[q]
                cnt[i] += 1
                cnt[j] += 1
                if d2 > 0.0:
                    d = math.sqrt(d2)
                    g = K.lattice_gain(d) / d
                    gx = g * dx
                    gy = g * dy
                    ax[p] += gx
                    ay[p] += gy
                    ax[q] -= gx
                    ay[q] -= gy
                hook(i, j, dx, dy, cs, sn, sensed)
    for p in range(n):
        i = order[p]
        lgx[i] = ax[p]
        lgy[i] = ay[p]
    finish(n, cnt, lgx, lgy)


@nb.njit(inline="always", **J)
def v3(x, y, cs, sn, n, cnt, lgx, lgy, sensed, order, xs, ys, ax, ay):
    r2 = K.SENSE_RANGE * K.SENSE_RANGE
    for i in range(n):
        cnt[i] = 0
        lgx[i] = 0.0
        lgy[i] = 0.0
        sensed[i] = 0
    for i in range(n):
        xi = x[i]
        yi = y[i]
        for j in range(i + 1, n):
            dx = x[j] - xi
            dy = y[j] - yi
            d2 = dx * dx + dy * dy
            if d2 < r2:
                cnt[i] += 1
                cnt[j] += 1
                if d2 > 0.0:
                    d = math.sqrt(d2)
                    g = K.lattice_gain(d) / d
                    gx = g * dx
                    gy = g * dy
                    lgx[i] += gx
                    lgy[i] += gy
                    lgx[j] -= gx
                    lgy[j] -= gy
                hook(i, j, dx, dy, cs, sn, sensed)
    finish(n, cnt, lgx, lgy)


@nb.njit(inline="always", **J)
def v6(x, y, cs, sn, n, cnt, lgx, lgy, sensed, order, rank, nbr, tx, ty, nt):
    # all pairs by index; lattice terms summed per robot in the sweep's order (partners by x-rank)
    r2 = K.SENSE_RANGE * K.SENSE_RANGE
    K.sort_by_x(x, n, order)
    for p in range(n):
        rank[order[p]] = p
    for i in range(n):
        cnt[i] = 0
        sensed[i] = 0
        nt[i] = 0
    for i in range(n):
        xi = x[i]
        yi = y[i]
        for j in range(i + 1, n):
            dx = x[j] - xi
            dy = y[j] - yi
            d2 = dx * dx + dy * dy
            if d2 < r2:
                cnt[i] += 1
                cnt[j] += 1
                if d2 > 0.0:
                    d = math.sqrt(d2)
                    g = K.lattice_gain(d) / d
                    gx = g * dx
                    gy = g * dy
                    c = nt[i]
                    nbr[i, c] = rank[j]
                    tx[i, c] = gx
                    ty[i, c] = gy
                    nt[i] = c + 1
                    c = nt[j]
                    nbr[j, c] = rank[i]
                    tx[j, c] = -gx
                    ty[j, c] = -gy
                    nt[j] = c + 1
                hook(i, j, dx, dy, cs, sn, sensed)
    for i in range(n):
        c = nt[i]
        if c > 2:  # insertion sort of the terms by the partner's rank (the sweep's summation order)
            for a in range(1, c):
                r = nbr[i, a]
                vx = tx[i, a]
                vy = ty[i, a]
                b = a - 1
                while b >= 0 and nbr[i, b] > r:
                    nbr[i, b + 1] = nbr[i, b]
                    tx[i, b + 1] = tx[i, b]
                    ty[i, b + 1] = ty[i, b]
                    b -= 1
                nbr[i, b + 1] = r
                tx[i, b + 1] = vx
                ty[i, b + 1] = vy
        sx = 0.0
        sy = 0.0
        for a in range(c):
            sx += tx[i, a]
            sy += ty[i, a]
        lgx[i] = sx
        lgy[i] = sy
    finish(n, cnt, lgx, lgy)


@nb.njit(**J)
def run(which, X, Y, cs, sn, steps, out):
    n = X.shape[1]
    cnt = np.zeros(n, np.int64)
    sensed = np.zeros(n, np.int64)
    lgx = np.zeros(n)
    lgy = np.zeros(n)
    order = np.arange(n)
    xs = np.zeros(n)
    ys = np.zeros(n)
    ax = np.zeros(n)
    ay = np.zeros(n)
    tot = 0
    rank = np.zeros(n, np.int64)
    nbr = np.zeros((n, n), np.int64)
    tx = np.zeros((n, n))
    ty = np.zeros((n, n))
    nt = np.zeros(n, np.int64)
    for s in range(steps):
        x = X[s]
        y = Y[s]
        if which == 0:
            v0(x, y, cs, sn, n, cnt, lgx, lgy, sensed, order, xs, ys, ax, ay)
        elif which == 1:
            v1(x, y, cs, sn, n, cnt, lgx, lgy, sensed, order, xs, ys, ax, ay, True)
        elif which == 2:
            v1(x, y, cs, sn, n, cnt, lgx, lgy, sensed, order, xs, ys, ax, ay, False)
        elif which == 4:
            v6(x, y, cs, sn, n, cnt, lgx, lgy, sensed, order, rank, nbr, tx, ty, nt)
        else:
            v3(x, y, cs, sn, n, cnt, lgx, lgy, sensed, order, xs, ys, ax, ay)
        if out.shape[0] > 0:
            for i in range(n):
                out[s, 0, i] = lgx[i]
                out[s, 1, i] = lgy[i]
                out[s, 2, i] = cnt[i]
                out[s, 3, i] = sensed[i]
        tot += cnt[0]
    return tot


def traj(n, side, steps, rng):
    x = rng.uniform(0, side, n)
    y = rng.uniform(0, side, n)
    X = np.empty((steps, n))
    Y = np.empty((steps, n))
    for s in range(steps):
        x = np.clip(x + rng.normal(0, 0.02, n), 0, side)
        y = np.clip(y + rng.normal(0, 0.02, n), 0, side)
        X[s] = x
        Y[s] = y
    return X, Y


def main() -> None:
    rng = np.random.default_rng(1)
    steps = 4000
    names = [
        "sweep (today)",
        "sorted copies + sweep",
        "sorted copies, all pairs",
        "all pairs, no sort",
        "all pairs, rank-ordered sums",
    ]
    for label, side in (("spread 20x20", 20.0), ("aggregated 5x5", 5.0)):
        res = {k: [] for k in range(5)}
        mism = {k: 0 for k in range(5)}
        nb_tot = 0
        work = 0
        for n in range(10, 20):
            X, Y = traj(n, side, steps, rng)
            cs = np.cos(rng.uniform(0, 6.3, n))
            sn = np.sin(rng.uniform(0, 6.3, n))
            outs = {}
            for k in range(5):
                o = np.zeros((steps, 4, n))
                run(k, X, Y, cs, sn, steps, o)
                outs[k] = o
            nb_tot += outs[0][:, 2].sum()
            work += n * steps
            for k in range(1, 5):
                mism[k] += int(np.sum(np.any(outs[k] != outs[0], axis=1)))
            empty = np.zeros((0, 4, n))
            for k in range(5):
                best = 1e9
                for _rep in range(5):
                    t0 = time.process_time()
                    run(k, X, Y, cs, sn, steps, empty)
                    best = min(best, time.process_time() - t0)
                res[k].append(best)
        print(f"{label}: {nb_tot / work:.2f} neighbours per robot")
        for k in range(5):
            ns = 1e9 * sum(res[k]) / work
            print(
                f"  {names[k]:28s} {ns:6.2f} ns/robot-step  x{sum(res[0]) / sum(res[k]):.2f}  "
                f"robot-steps differing {mism[k]}"
            )


if __name__ == "__main__":
    main()
