"""The lanes engine's step loop (issue 35): L runs of one swarm size stepped together, lanes innermost.

A template like :mod:`swarmkit.sim.loop` (:mod:`swarmkit.sim.compose` writes a copy per (controller,
fitness), whose globals bind that pair's compiled parts; the same parts as the scalar loop's).

Layout. The runs of one group share a swarm size ``n``; their per-robot fields are gathered into
``FL[field, robot, lane]`` and ``IL[field, robot, lane]`` for the whole call and scattered back after it,
so the rest of the package sees the batch's own ``[run, field, robot]`` arrays. The engine's own phases
run over ``[robot, lane]`` rows with the lanes innermost, branch-free, so LLVM compiles them to SIMD code:

- the headings' cos and sin;
- sensing, in two passes: every pair of robots tested in every lane at once (the squared distance against
  the range; no x-sort: in a run of 10-30 robots a masked all-pairs test is cheaper than a sorted sweep's
  branches), giving the counts and a bit mask of each robot's partners; then, one lane at a time, only the
  pairs in range (0.1-2 neighbours per robot): their lattice terms (the square root and three divisions),
  summed in robot-index order, and the controller's pair hook;
- the wall-grid cell of every robot (a gather from the batch's cell pointers);
- commands and kinematics, with the look-ahead wall test taken out of the lanes: a first pass computes the
  candidate motion and flags the robots whose look-ahead can meet a wall (their grid cell lists a wall, or
  they are outside the grid, or move farther than the cell lists reach), a scalar pass tests only those,
  and a commit pass (selects, no conditional loads) takes the motion and rotates the headings.

The rare paths stay scalar, one lane at a time: the pairs in range, the controller itself (its decisions,
draws and wall probes: it runs unchanged, on each lane's strided view of the fields), the wall tests, the
items, the hooks and the logs.

Why the kernel is compiled with ``noalias``: without it LLVM must prove at run time that the rows a lane
loop reads and writes do not overlap, gives up ("too many memory checks") and leaves the loops scalar.
The flag is numba's own (its ``Flags.noalias``), which its decorator does not expose; :mod:`swarmkit.sim
.lanes` maps it, for the numba version it is tested with.

Determinism: the same arithmetic in every lane (no fast-math: IEEE operations give the same bits in a
vector lane and in the scalar remainder), a run's draws from its own generator in the scalar loop's order
within the run, so a run's result depends only on its seed: not on the group, its size L, the lane it is
in or the threads. The bits differ from the scalar engine's (the lattice sums in another order), the
statistics do not (scripts/same-statistics.sh).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from numba.cpython.unsafe.numbers import trailing_zeros

from swarmkit.sim import kernels as K
from swarmkit.sim.compose import parts_for
from swarmkit.sim.lanes import CORE_OPTIONS

_PARTS = parts_for(__name__)
controller_init = _PARTS.init
control = _PARTS.control
sense_pair = _PARTS.pair
begin_step = _PARTS.begin_step
end_step = _PARTS.end_step
fitness = _PARTS.fitness
ORIENTED = _PARTS.oriented
N_ACC = max(_PARTS.n_acc, 1)
ITEM_RADIUS = _PARTS.item_radius
HAS_PAIR = _PARTS.pair is not K.no_pair
PROFILE = _PARTS.profile  # the profiling copy (benchmarks/bench_phases.py --engine lanes)

_JIT = {"cache": True, "error_model": "numpy"}
#: The lanes' inner loops: no reference counting (they allocate nothing) and no aliasing between the
#: arrays they are passed (each is its own allocation: :func:`run_group`).
_CORE = {"_nrt": False, **CORE_OPTIONS, **_JIT}


@nb.njit(inline="always", **_JIT)
def gain_over_d(d):
    """:func:`swarmkit.sim.kernels.lattice_gain` (d) / d, branch-free: within the sensing range K_A d is
    below 1.8e-4, where the gain's series is the one the scalar engine takes (the same expression, so the
    same bits). A form with one division instead of three measured no faster (the lanes are bound by
    the square root and the divisions either way)."""
    z = K.K_A * d
    e = 1.0 - z * (1.0 - z * (0.5 - z * (1.0 / 6.0 - z * (1.0 / 24.0))))
    return (1.0 / (1.0 + K._EXP_KAW * e) - K.K_R / d) / d


@nb.njit(**_CORE)
def sense_lanes(n, L, X, Y, cnt, lgx, lgy, bits):
    """Which pairs are in range, every lane, branch-free: the counts, and in ``bits[w, i, l]`` bit ``j % 64``
    of word ``w = j // 64`` for every partner ``j > i`` of robot ``i`` (the pairs' own pass,
    :func:`pairs_lane`, visits only those). The test is the squared distance's, as the scalar engine's;
    the square root and the divisions of the lattice term wait for the few pairs in range (the lattice
    vectors are zeroed here, summed there)."""
    r2 = K.SENSE_RANGE * K.SENSE_RANGE
    for w in range(bits.shape[0]):
        for i in range(n):
            for l in range(L):
                bits[w, i, l] = 0
    for i in range(n):
        for l in range(L):
            cnt[i, l] = 0
            lgx[i, l] = 0.0
            lgy[i, l] = 0.0
    for i in range(n):
        for j in range(i + 1, n):
            w = j >> 6
            b = j & 63
            for l in range(L):
                dx = X[j, l] - X[i, l]
                dy = Y[j, l] - Y[i, l]
                m = dx * dx + dy * dy < r2
                cnt[i, l] += m
                cnt[j, l] += m
                bits[w, i, l] |= np.int64(m) << b


@nb.njit(inline="always", **_JIT)
def pairs_lane(n, l, X, Y, bits, lgx, lgy, cs, sn, sensed, F, I, params):
    """Lane ``l``'s pairs in range, in the scalar engine's arithmetic: the lattice vectors (each robot's
    terms summed in its partners' index order) and the controller's pair hook. Scalar, one lane at a
    time: a robot has 0.1-2 neighbours, so the square root and the three divisions of a term are paid
    for those pairs only."""
    for i in range(n):
        sensed[i] = 0
    for i in range(n):
        for w in range(bits.shape[0]):
            word = bits[w, i, l]
            while word != 0:
                j = (w << 6) + trailing_zeros(word)
                word &= word - 1
                dx = X[j, l] - X[i, l]
                dy = Y[j, l] - Y[i, l]
                d2 = dx * dx + dy * dy
                if d2 > 0.0:
                    g = gain_over_d(math.sqrt(d2))
                    gx = g * dx
                    gy = g * dy
                    lgx[i, l] += gx
                    lgy[i, l] += gy
                    lgx[j, l] -= gx
                    lgy[j, l] -= gy
                if HAS_PAIR:
                    sense_pair(i, j, dx, dy, cs, sn, sensed, F, I, params)


@nb.njit(**_CORE)
def lattice_scale_lanes(n, L, cnt, lgx, lgy):
    """The lattice vectors' scale, 1 + 1 / (neighbours), every lane."""
    for i in range(n):
        for l in range(L):
            c = cnt[i, l]
            f = 1.0 + 1.0 / c if c > 0 else 1.0
            lgx[i, l] *= f
            lgy[i, l] *= f


@nb.njit(**_CORE)
def headings_lanes(n, L, PSI, cs, sn):
    """cos and sin of every heading, every lane."""
    for i in range(n):
        for l in range(L):
            cs[i, l] = math.cos(PSI[i, l])
            sn[i, l] = math.sin(PSI[i, l])


@nb.njit(**_CORE)
def motion_lanes(n, L, X, Y, VX, VY, cs, sn, ref, cell, rc2, cand, flag):
    """Commands and kinematics of every robot in every lane: the candidate state into ``cand`` (x, y,
    vx, vy, dpsi, look-ahead x, y) and ``flag`` 1 where the look-ahead needs a wall test."""
    for i in range(n):
        for l in range(L):
            x = X[i, l]
            y = Y[i, l]
            if ORIENTED:
                v = min(max(ref[0, i, l], -K.ORIENTED_CLIP), K.ORIENTED_CLIP)
                ux = v * cs[i, l]
                uy = v * sn[i, l]
                dpsi = ref[1, i, l] * K.DT
            else:
                ux = min(max(ref[0, i, l], -K.PARTICLE_CLIP), K.PARTICLE_CLIP)
                uy = min(max(ref[1, i, l], -K.PARTICLE_CLIP), K.PARTICLE_CLIP)
                dpsi = 0.0
            vx = VX[i, l]
            vy = VY[i, l]
            ax = K.VEL_GAIN * (ux - vx)
            ay = K.VEL_GAIN * (uy - vy)
            vxn = vx + ax * K.DT
            vyn = vy + ay * K.DT
            xn = x + vxn * K.DT + 0.5 * ax * K.DT * K.DT
            yn = y + vyn * K.DT + 0.5 * ay * K.DT * K.DT
            qx = xn + vxn * K.LOOKAHEAD
            qy = yn + vyn * K.LOOKAHEAD
            a0 = cell[0, i, l]
            a1 = cell[1, i, l]
            ddx = qx - x
            ddy = qy - y
            far = ddx * ddx + ddy * ddy > rc2[l]
            flag[i, l] = (a0 < 0) | (a1 > a0) | far
            cand[0, i, l] = xn
            cand[1, i, l] = yn
            cand[2, i, l] = vxn
            cand[3, i, l] = vyn
            cand[4, i, l] = dpsi
            cand[5, i, l] = qx
            cand[6, i, l] = qy


@nb.njit(**_CORE)
def commit_lanes(n, L, resync, X, Y, VX, VY, PSI, cs, sn, MOVING, cand, flag):
    """The step's motion, every lane: a robot whose look-ahead met a wall (``flag`` 2) stops where it is
    (velocity 0, no longer moving); the others take their candidate state. The headings' cos and sin are
    rotated when ``resync`` > 1 (exactly recomputed where the turn is large: rare, and not vectorised)."""
    for i in range(n):
        for l in range(L):
            # every load unconditional, then selects: a load under a condition stops LLVM's vectoriser
            hit = flag[i, l] == 2
            x = X[i, l]
            y = Y[i, l]
            moving = MOVING[i, l]
            cx = cand[0, i, l]
            cy = cand[1, i, l]
            cvx = cand[2, i, l]
            cvy = cand[3, i, l]
            X[i, l] = x if hit else cx
            Y[i, l] = y if hit else cy
            VX[i, l] = 0.0 if hit else cvx
            VY[i, l] = 0.0 if hit else cvy
            MOVING[i, l] = 0 if hit else moving
    if ORIENTED:
        for i in range(n):
            for l in range(L):
                hit = flag[i, l] == 2
                psi = PSI[i, l]
                dpsi = cand[4, i, l]
                PSI[i, l] = psi if hit else psi + dpsi
    if ORIENTED and resync > 1:
        for i in range(n):
            for l in range(L):
                c = cs[i, l]
                s = sn[i, l]
                dpsi = cand[4, i, l]
                rc, rs = K.rotate(c, s, dpsi)
                turn = (flag[i, l] != 2) & (dpsi != 0.0)
                cs[i, l] = rc if turn else c
                sn[i, l] = rs if turn else s
    if ORIENTED and resync > 1:
        for i in range(n):
            for l in range(L):
                if flag[i, l] != 2 and abs(cand[4, i, l]) >= K.TRIG_SMALL:
                    cs[i, l] = math.cos(PSI[i, l])
                    sn[i, l] = math.sin(PSI[i, l])


@nb.njit(**_CORE)
def cells_lanes(n, L, X, Y, gl, rows, cptr, cell):
    """:func:`swarmkit.sim.kernels.cell_range` of every robot in every lane, branch-free: ``gl[:, l]`` is
    lane ``l``'s wall grid (its run's ``B.gm`` row: x0, y0, 1 / h, nx, ny, ...), ``rows[l]`` its run's row of
    ``cptr``. The cell index is
    taken of the clamped coordinates (the same cell inside the grid, a valid one outside, where the
    result is -1 anyway), so that every lane's gather stays in bounds."""
    for i in range(n):
        for l in range(L):
            fx = (X[i, l] - gl[K.G_X0, l]) * gl[K.G_INVH, l]
            fy = (Y[i, l] - gl[K.G_Y0, l]) * gl[K.G_INVH, l]
            nx = gl[K.G_NX, l]
            ny = gl[K.G_NY, l]
            inside = (fx >= 0.0) & (fy >= 0.0) & (fx < nx) & (fy < ny)
            ix = int(min(max(fx, 0.0), nx - 1.0))
            iy = int(min(max(fy, 0.0), ny - 1.0))
            c = iy * int(nx) + ix
            a0 = cptr[rows[l], c]
            a1 = cptr[rows[l], c + 1]
            cell[0, i, l] = a0 if inside else -1
            cell[1, i, l] = a1 if inside else -1


@nb.njit(inline="always", **_JIT)
def wall_kill(n, L, B, runs, X, Y, cell, cand, flag):
    """The look-ahead wall test of the flagged robots, one lane at a time: ``flag`` 2 where it hits."""
    for l in range(L):
        r = runs[l]
        walls = B.walls[r]
        n_walls = B.n_walls[r]
        cidx = B.cidx[r]
        rc2 = B.gm[r, K.G_RCHECK2]
        for i in range(n):
            if flag[i, l] == 0:
                continue
            x = X[i, l]
            y = Y[i, l]
            qx = cand[5, i, l]
            qy = cand[6, i, l]
            a0 = cell[0, i, l]
            a1 = cell[1, i, l]
            ddx = qx - x
            ddy = qy - y
            hit = False
            if a0 < 0 or ddx * ddx + ddy * ddy > rc2:
                hit = K.hits_wall(x, y, qx, qy, walls, n_walls)
            else:
                for kw in range(a0, a1):
                    wk = cidx[kw]
                    w = walls[wk]
                    if K.segments_intersect(x, y, qx, qy, w[0], w[1], w[2], w[3]):
                        hit = True
                        break
            flag[i, l] = 2 if hit else 1


@nb.njit(inline="always", **_JIT)
def world_of(B, r, l, fg, fhead, fnext, fcell, pend, grabs):
    """Run ``r``'s :class:`swarmkit.sim.kernels.World`, its item scratch from lane ``l``'s rows."""
    return K.World(
        B.walls[r], B.n_walls[r], B.gm[r], B.cptr[r], B.cidx[r], B.sbox[r], B.reach[r], B.items[r],
        B.taken[r], B.n_items, fg[l], fhead[l], fnext[l], fcell[l], pend[l], grabs[l],
    )  # fmt: skip


@nb.njit(_nrt=False, **_JIT)
def lanes_core(n_do, step0, resync, params, n, runs, B, FL, IL, cnt, lgx, lgy, sensed, bits, cell, ref, cand,
               flag, gl, acc, fg, fhead, fnext, fcell, pend, grabs, prof):  # fmt: skip
    """Steps ``step0 + 1 .. step0 + n_do`` of one group's lanes, without logging (module docstring). The
    profiling copy (``PROFILE``) sums each phase's cycles into ``prof`` (:data:`swarmkit.sim.kernels.P_HEAD`
    ...: the x-sort slot stays 0, the sweep slot is the in-range test, the sense slot the pairs in range)."""
    L = runs.shape[0]
    X = FL[K.F_X]
    Y = FL[K.F_Y]
    VX = FL[K.F_VX]
    VY = FL[K.F_VY]
    PSI = FL[K.F_PSI]
    cs = FL[K.F_COS]
    sn = FL[K.F_SIN]
    MOVING = IL[K.I_MOVING]
    for k in range(n_do):
        stepno = step0 + k + 1
        t = K.cycles() if PROFILE else 0
        if ORIENTED and (resync <= 1 or (stepno - 1) % resync == 0):
            headings_lanes(n, L, PSI, cs, sn)
        if PROFILE:
            t = K.lap(prof, K.P_HEAD, t)
        sense_lanes(n, L, X, Y, cnt, lgx, lgy, bits)
        if PROFILE:
            t = K.lap(prof, K.P_SWEEP, t)
            prof[K.P_ALL_ROBOT_STEPS] += n * L
            for l in range(L):
                for i in range(n):
                    prof[K.P_NEIGHBOURS] += cnt[i, l]
            t = K.cycles()
        for l in range(L):
            Fl = FL[:, :, l]
            Il = IL[:, :, l]
            pairs_lane(n, l, X, Y, bits, lgx, lgy, cs[:, l], sn[:, l], sensed[:, l], Fl, Il, params)
        lattice_scale_lanes(n, L, cnt, lgx, lgy)
        if PROFILE:
            t = K.lap(prof, K.P_SENSE, t)
        cells_lanes(n, L, X, Y, gl, runs, B.cptr, cell)
        if PROFILE:
            t = K.lap(prof, K.P_CELL, t)
        for l in range(L):
            r = runs[l]
            Fl = FL[:, :, l]
            Il = IL[:, :, l]
            csl = cs[:, l]
            snl = sn[:, l]
            sl = sensed[:, l]
            RS = B.RS[r]
            begin_step(RS, acc[l], params)
            control(
                n, stepno, X[:, l], Y[:, l], csl, snl, cnt[:, l], lgx[:, l], lgy[:, l], sl, cell[:, :, l], Fl,
                Il, RS, acc[l], params, B.policy[r], B.counts[r], B.stats[r], B.rng[r], B.rcounts[r],
                world_of(B, r, l, fg, fhead, fnext, fcell, pend, grabs), ref[:, :, l],
            )  # fmt: skip
            if PROFILE:
                t = K.lap(prof, K.P_CONTROL, t)
        motion_lanes(n, L, X, Y, VX, VY, cs, sn, ref, cell, gl[K.G_RCHECK2], cand, flag)
        wall_kill(n, L, B, runs, X, Y, cell, cand, flag)
        commit_lanes(n, L, resync, X, Y, VX, VY, PSI, cs, sn, MOVING, cand, flag)
        if PROFILE:
            t = K.lap(prof, K.P_MOTION, t)
        for l in range(L):
            r = runs[l]
            end_step(B.RS[r], acc[l], params)
            if grabs[l, 0] > 0:
                items = B.items[r]
                taken = B.taken[r]
                for f in range(B.n_items):
                    if taken[f] == stepno:
                        items[0, f] = pend[l, 0, f]
                        items[1, f] = pend[l, 1, f]
                        K.item_move(f, items[0, f], items[1, f], fg[l], fhead[l], fnext[l], fcell[l])
                grabs[l, 0] = 0
        if PROFILE:
            K.lap(prof, K.P_END, t)
            if K.lap_keep(prof, K.P_HEAD, K.P_END, K.P_ROBOT_STEPS, n * L):
                prof[K.P_STEPS] += 1


@nb.njit(**_JIT)
def log_lane(smp, params, n, B, r, FL, IL, l, parent, order):
    """Log sample ``smp`` of lane ``l`` (run ``r``), while the logs have room (:func:`swarmkit.sim.loop
    .log_run`'s rows): the robots, the robots per state, and F_g (``order``: the lane's permutation of the
    robots, which a fitness may sort in place, as :func:`swarmkit.sim.kernels.n_clusters` does)."""
    lf = B.lf[r]
    if smp < lf.shape[0]:
        F = FL[:, :, l]
        I = IL[:, :, l]
        ST = I[K.I_ST]
        lx = B.lx[r]
        if smp < lx.shape[0]:
            ly = B.ly[r]
            lh = B.lh[r]
            ls = B.ls[r]
            for i in range(n):
                lx[smp, i] = F[K.F_X, i]
                ly[smp, i] = F[K.F_Y, i]
                lh[smp, i] = K.wrap_pi(F[K.F_PSI, i])
                ls[smp, i] = ST[i]
        hist = B.hist[r]
        if smp < hist.shape[0]:
            for i in range(n):
                if ST[i] >= 0:
                    hist[smp, ST[i]] += 1
        lf[smp] = fitness(n, F, I, B.RS[r], params, parent, order)


@nb.njit(**_JIT)
def run_group(n_do, step0, resync, params, n, runs, B, do_log, prof):
    """Advance the runs ``runs`` (all of swarm size ``n``) by ``n_do`` steps as lanes of one group: gather
    their fields, step them in blocks that end at the log instants, log, scatter the fields back."""
    L = runs.shape[0]
    nF = B.F.shape[1]
    nI = B.I.shape[1]
    FL = np.empty((nF, n, L))
    IL = np.empty((nI, n, L), np.int64)
    for l in range(L):
        r = runs[l]
        for f in range(nF):
            for i in range(n):
                FL[f, i, l] = B.F[r, f, i]
        for f in range(nI):
            for i in range(n):
                IL[f, i, l] = B.I[r, f, i]
    cnt = np.zeros((n, L), np.int64)
    lgx = np.zeros((n, L))
    lgy = np.zeros((n, L))
    sensed = np.zeros((n, L), np.int64)
    bits = np.zeros(((n + 63) // 64, n, L), np.int64)
    cell = np.zeros((2, n, L), np.int64)
    ref = np.zeros((2, n, L))
    cand = np.zeros((7, n, L))
    flag = np.zeros((n, L), np.int64)
    gl = np.empty((K.NG, L))  # every lane's wall grid (B.gm's rows), lanes innermost
    acc = np.zeros((L, N_ACC))
    n_items = B.n_items
    fg = np.zeros((L, 5))
    fhead = np.empty((L, K.ITEM_GRID_MAX * K.ITEM_GRID_MAX if n_items > 0 else 0), np.int64)
    fnext = np.empty((L, max(n_items, 1)), np.int64)
    fcell = np.empty((L, max(n_items, 1)), np.int64)
    pend = np.empty((L, 2, max(n_items, 1)))
    grabs = np.zeros((L, 1), np.int64)
    order = np.empty((L, n), np.int64)
    parent = np.empty(n, np.int64)
    for l in range(L):
        r = runs[l]
        for k in range(K.NG):
            gl[k, l] = B.gm[r, k]
        for i in range(n):
            order[l, i] = i
        if n_items > 0:
            rf = params[ITEM_RADIUS] if ITEM_RADIUS >= 0 else 1.0
            items = B.items[r]
            K.item_grid_build(items[0], items[1], n_items, B.sbox[r], rf, fg[l], fhead[l], fnext[l], fcell[l])
    done = 0
    while done < n_do:
        first = step0 + done + 1
        block = min(n_do - done, K.LOG_EVERY - (first - 1) % K.LOG_EVERY)
        lanes_core(
            block, first - 1, resync, params, n, runs, B, FL, IL, cnt, lgx, lgy, sensed, bits, cell, ref,
            cand, flag, gl, acc, fg, fhead, fnext, fcell, pend, grabs, prof,
        )  # fmt: skip
        done += block
        stepno = step0 + done
        if do_log and stepno % K.LOG_EVERY == 0:
            for l in range(L):
                log_lane(stepno // K.LOG_EVERY - 1, params, n, B, runs[l], FL, IL, l, parent, order[l])
    for l in range(L):
        r = runs[l]
        for f in range(nF):
            for i in range(n):
                B.F[r, f, i] = FL[f, i, l]
        for f in range(nI):
            for i in range(n):
                B.I[r, f, i] = IL[f, i, l]


@nb.njit(parallel=True, **_JIT)
def advance_lanes(n_do, step0, resync, params, B, do_log, group_runs, group_start, group_n):
    """Advance every group of a batch by ``n_do`` steps: group ``g`` is the runs ``group_runs[group_start[g]
    : group_start[g + 1]]``, all of swarm size ``group_n[g]`` (:func:`swarmkit.sim.lanes.groups`); groups
    are independent, so ``prange`` over groups."""
    no_prof = np.zeros(0)
    for g in nb.prange(group_n.shape[0]):
        runs = group_runs[group_start[g] : group_start[g + 1]]
        run_group(n_do, step0, resync, params, group_n[g], runs, B, do_log, no_prof)


@nb.njit(**_JIT)
def profile_lanes(n_do, step0, resync, params, B, do_log, group_runs, group_start, group_n, prof):
    """:func:`advance_lanes` on one thread in the profiling copy: every group's cycles per phase summed into
    ``prof`` (``2 * N_PROFILE``; benchmarks/bench_phases.py)."""
    for g in range(group_n.shape[0]):
        runs = group_runs[group_start[g] : group_start[g + 1]]
        run_group(n_do, step0, resync, params, group_n[g], runs, B, do_log, prof)
