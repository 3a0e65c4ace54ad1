"""The engines' step loop, written once for every controller (a template: :mod:`swarmkit.sim.compose` runs a
copy of this file per (controller, fitness), whose globals below bind that pair's compiled parts).

Per step: the headings' cos and sin (oriented agents); sensing of every robot from the positions at the
start of the step (neighbour counts, the lattice vectors, and the controller's ``pair`` hook per pair in
range); then the controller (``control``, over all robots in index order: decisions, wall probes, each
robot's motion reference); then robot by robot the agent's command (particle: box clip; oriented: forward
clip and yaw) and the original's kinematics with the 1 s look-ahead wall kill (docs/fidelity.md, the wall
rows); then the controller's ``end_step`` and the items taken during the step reappear at their new places.
The update is synchronous (Jacobi): a controller reads only its own robot's state, the sensing results and
run state as it was at the start of the step (its ``begin_step`` copies what it needs into ``acc``).

Why the controller loops over the robots itself rather than being called per robot: passing a dozen arrays
into a per-robot function costs atomic reference counts per robot and step that LLVM cannot always prune,
which measured 3-5x the physics; once per step they cost nothing that shows.

``external=True`` (the pymunk engine, :mod:`swarmkit.sim.rigid`, one step per call): nothing moves; each
robot's commanded global velocity and heading change go to ``U[0:3, i]`` for the other physics to apply,
so both engines run this one controller code.

Determinism: a run's draws come from its own generator in a fixed order (robot index order within a step),
so its result does not depend on the batch, the threads or how the steps are chunked.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from swarmkit.sim import kernels as K
from swarmkit.sim.compose import parts_for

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
PROFILE = _PARTS.profile  # the profiling copy (profile_batch); a constant, so the engines' copy has no timers

_JIT = {"cache": True, "error_model": "numpy"}


@nb.njit(inline="always", **_JIT)
def sense(x, y, cs, sn, n, cnt, lgx, lgy, sensed, order, F, I, params):
    """Neighbour counts, the lattice vectors and the controller's per-pair sensing (:func:`sweep`)."""
    sweep(x, y, cs, sn, n, cnt, lgx, lgy, sensed, order, F, I, params, True)


@nb.njit(inline="always", **_JIT)
def sweep(x, y, cs, sn, n, cnt, lgx, lgy, sensed, order, F, I, params, hook):
    """Neighbour counts, global-frame lattice vectors L and the controller's per-pair sensing.

    L_i = (1 + 1/n_i) * sum_j g(d_ij) (dx, dy) / d_ij over neighbours d_ij < 1.8 m (strict). A coincident
    pair (d = 0, measure zero) counts as neighbours but adds nothing to L (its bearing is undefined). Pairs
    are found by a sweep over robots sorted by x (``order``, kept between calls; see
    :func:`swarmkit.sim.kernels.sort_by_x`): only pairs less than 1.8 m apart in x are looked at.
    ``hook`` False (the profile's copy, a constant) leaves the pair hook out.
    """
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
                if hook:
                    sense_pair(i, j, dx, dy, cs, sn, sensed, F, I, params)
    for i in range(n):
        if cnt[i] > 0:
            f = 1.0 + 1.0 / cnt[i]
            lgx[i] *= f
            lgy[i] *= f


@nb.njit(inline="always", **_JIT)
def run_view(B, r):
    """Run ``r``'s view of the batch arrays (:class:`swarmkit.sim.kernels.RunArrays`)."""
    return K.RunArrays(
        B.F[r],
        B.I[r],
        B.RS[r],
        B.stats[r],
        B.counts[r],
        B.rng[r],
        B.policy[r],
        B.walls[r],
        B.n_walls[r],
        B.gm[r],
        B.cptr[r],
        B.cidx[r],
        B.sbox[r],
        B.reach[r],
        B.items[r],
        B.taken[r],
        B.lx[r],
        B.ly[r],
        B.lh[r],
        B.ls[r],
        B.lf[r],
        B.rcounts[r],
        B.hist[r],
        B.n_items,
    )


@nb.njit(**_JIT)
def run_steps(n_do, step0, resync, params, n, R, external, U, do_log, prof):
    """Advance one run (``R``, its :class:`RunArrays`) by ``n_do`` steps (``step0 + 1 .. step0 + n_do``),
    logging every 10th step when ``do_log`` (F_g into ``lf`` while it has room; the robots into
    ``lx``..``ls`` only while they have room, so zero-length robot logs give the fitness-only mode; robots
    per state into ``hist`` while it has room). ``resync`` > 1: see :func:`swarmkit.sim.kernels.rotate`.

    The steps themselves run in :func:`steps_core`, compiled without numba's reference counting: it
    passes the run's arrays to the controller's parts every step, and the atomic reference counts of those
    passes measured about a tenth of the engine's time at the paper's swarm sizes. So the core allocates
    nothing (nor may a controller's parts); this function allocates its scratch arrays and writes the log
    samples (F_g may allocate) between blocks of steps that end at a log instant. ``prof``: the profiling
    copy's per-phase cycles (:func:`profile_batch`; unused, and empty, in the engines' copy).
    """
    wi = np.zeros((3, n), np.int64)  # neighbour counts, controller's sensing, x-sort order (kept per call)
    wi[2] = np.arange(n)
    wf = np.zeros((2, n))  # lattice x, y
    parent = np.empty(n, np.int64)
    n_items = R.n_items
    items = R.items
    fg = np.zeros(5)
    fhead = np.empty(K.ITEM_GRID_MAX * K.ITEM_GRID_MAX if n_items > 0 else 0, np.int64)
    fnext = np.empty(max(n_items, 1), np.int64)
    fcell = np.empty(max(n_items, 1), np.int64)
    pend = np.empty((2, max(n_items, 1)))
    grabs = np.zeros(1, np.int64)
    if n_items > 0:
        rf = params[ITEM_RADIUS] if ITEM_RADIUS >= 0 else 1.0
        K.item_grid_build(items[0], items[1], n_items, R.sbox, rf, fg, fhead, fnext, fcell)
    world = K.World(
        R.walls, R.n_walls, R.gm, R.cptr, R.cidx, R.sbox, R.reach, items, R.taken, n_items, fg, fhead, fnext,
        fcell, pend, grabs,
    )  # fmt: skip
    acc = np.zeros(N_ACC)
    cell = np.empty((2, n), np.int64)  # each robot's wall-grid cell list (start, end), -1 outside the grid
    ref = np.zeros((2, n))  # each robot's motion reference of the step, from the controller
    done = 0
    while done < n_do:
        first = step0 + done + 1  # the block's first step; it ends at the next log instant or at n_do
        block = min(n_do - done, K.LOG_EVERY - (first - 1) % K.LOG_EVERY)
        steps_core(block, first - 1, resync, params, n, R, external, U, world, wi, wf, acc, cell, ref, prof)
        done += block
        stepno = step0 + done
        if do_log and stepno % K.LOG_EVERY == 0:
            log_run(stepno // K.LOG_EVERY - 1, params, n, R, parent, wi[2], prof)


@nb.njit(inline="always", **_JIT)
def log_run(smp, params, n, R, parent, order, prof):
    """Log sample ``smp`` of one run, while the logs have room: the robots (when the robot log is kept),
    the robots per state (when the histogram is kept) and F_g."""
    if smp < R.lf.shape[0]:
        t = K.cycles() if PROFILE else 0
        F = R.F
        ST = R.I[K.I_ST]
        if smp < R.lx.shape[0]:  # per-robot log (empty in the fitness-only mode)
            for i in range(n):
                R.lx[smp, i] = F[K.F_X, i]
                R.ly[smp, i] = F[K.F_Y, i]
                R.lh[smp, i] = K.wrap_pi(F[K.F_PSI, i])
                R.ls[smp, i] = ST[i]
        if smp < R.hist.shape[0]:  # per-sample state histogram
            for i in range(n):
                if ST[i] >= 0:
                    R.hist[smp, ST[i]] += 1
        if PROFILE:
            t = K.lap(prof, K.P_LOG, t)
        R.lf[smp] = fitness(n, F, R.I, R.RS, params, parent, order)
        if PROFILE:
            K.lap(prof, K.P_FIT, t)
            K.lap_keep(prof, K.P_LOG, K.P_FIT, K.P_SAMPLES, 1)


@nb.njit(_nrt=False, **_JIT)
def steps_core(n_do, step0, resync, params, n, R, external, U, world, wi, wf, acc, cell, ref, prof):
    """Steps ``step0 + 1 .. step0 + n_do`` of one run, without logging (module docstring). The profiling
    copy (``PROFILE``) also sums each phase's cycles into ``prof`` (:data:`swarmkit.sim.kernels.P_HEAD`
    ...) and, before the sensing, times the x-sort and the sensing without the pair hook on their own."""
    cnt = wi[0]
    sensed = wi[1]
    order = wi[2]
    lgx = wf[0]
    lgy = wf[1]
    F = R.F
    I = R.I
    RS = R.RS
    X = F[K.F_X]
    Y = F[K.F_Y]
    VX = F[K.F_VX]
    VY = F[K.F_VY]
    PSI = F[K.F_PSI]
    cs = F[K.F_COS]
    sn = F[K.F_SIN]
    MOVING = I[K.I_MOVING]
    gm = R.gm
    rc2 = gm[K.G_RCHECK2]
    walls = R.walls
    n_walls = R.n_walls
    cidx = R.cidx
    n_items = R.n_items
    items = R.items
    taken = R.taken
    fg = world.fg
    fhead = world.fhead
    fnext = world.fnext
    fcell = world.fcell
    pend = world.pend
    grabs = world.grabs
    cptr = R.cptr
    policy = R.policy
    counts = R.counts
    stats = R.stats
    rng = R.rng
    rcounts = R.rcounts
    for k in range(n_do):
        stepno = step0 + k + 1
        t = K.cycles() if PROFILE else 0
        if ORIENTED and (resync <= 1 or external or (stepno - 1) % resync == 0):
            for i in range(n):
                cs[i] = math.cos(PSI[i])
                sn[i] = math.sin(PSI[i])
        if PROFILE:
            t = K.lap(prof, K.P_HEAD, t)
            K.sort_by_x(X, n, order)  # the step's sort (sense's own then finds the order sorted)
            t = K.lap(prof, K.P_SORT, t)
            sweep(X, Y, cs, sn, n, cnt, lgx, lgy, sensed, order, F, I, params, False)
            t = K.lap(prof, K.P_SWEEP, t)
        sense(X, Y, cs, sn, n, cnt, lgx, lgy, sensed, order, F, I, params)
        if PROFILE:
            t = K.lap(prof, K.P_SENSE, t)
            prof[K.P_ALL_ROBOT_STEPS] += n
            for i in range(n):
                prof[K.P_NEIGHBOURS] += cnt[i]
            t = K.cycles()
        for i in range(n):
            cell[0, i], cell[1, i] = K.cell_range(X[i], Y[i], gm, cptr)
        if PROFILE:
            t = K.lap(prof, K.P_CELL, t)
        begin_step(RS, acc, params)
        control(
            n, stepno, X, Y, cs, sn, cnt, lgx, lgy, sensed, cell, F, I, RS, acc, params, policy, counts,
            stats, rng, rcounts, world, ref,
        )  # fmt: skip
        if PROFILE:
            t = K.lap(prof, K.P_CONTROL, t)
        for i in range(n):
            x = X[i]
            y = Y[i]
            c = cs[i]
            s = sn[i]
            a0 = cell[0, i]
            a1 = cell[1, i]
            if ORIENTED:
                v = min(max(ref[0, i], -K.ORIENTED_CLIP), K.ORIENTED_CLIP)
                ux = v * c
                uy = v * s
                dpsi = ref[1, i] * K.DT
            else:
                ux = min(max(ref[0, i], -K.PARTICLE_CLIP), K.PARTICLE_CLIP)
                uy = min(max(ref[1, i], -K.PARTICLE_CLIP), K.PARTICLE_CLIP)
                dpsi = 0.0
            if external:  # another engine integrates the commands (swarmkit.sim.rigid)
                U[0, i] = ux
                U[1, i] = uy
                U[2, i] = dpsi
                continue
            # kinematics and the 1 s look-ahead wall kill (docs/design.md, "Time and motion", "Walls")
            vx = VX[i]
            vy = VY[i]
            ax = K.VEL_GAIN * (ux - vx)
            ay = K.VEL_GAIN * (uy - vy)
            vxn = vx + ax * K.DT
            vyn = vy + ay * K.DT
            xn = x + vxn * K.DT + 0.5 * ax * K.DT * K.DT
            yn = y + vyn * K.DT + 0.5 * ay * K.DT * K.DT
            qx = xn + vxn * K.LOOKAHEAD
            qy = yn + vyn * K.LOOKAHEAD
            hit = False
            if a0 < 0 or a1 > a0:
                ddx = qx - x
                ddy = qy - y
                if a0 < 0 or ddx * ddx + ddy * ddy > rc2:
                    hit = K.hits_wall(x, y, qx, qy, walls, n_walls)
                else:
                    for kw in range(a0, a1):
                        wk = cidx[kw]
                        if K.segments_intersect(
                            x, y, qx, qy, walls[wk, 0], walls[wk, 1], walls[wk, 2], walls[wk, 3]
                        ):
                            hit = True
                            break
            elif (qx - x) * (qx - x) + (qy - y) * (qy - y) > rc2:
                hit = K.hits_wall(x, y, qx, qy, walls, n_walls)
            if hit:
                VX[i] = 0.0
                VY[i] = 0.0
                MOVING[i] = 0
            else:
                X[i] = xn
                Y[i] = yn
                VX[i] = vxn
                VY[i] = vyn
                PSI[i] += dpsi
                if resync > 1 and dpsi != 0.0:  # next step's cos/sin (exact ones at resync steps)
                    if abs(dpsi) < K.TRIG_SMALL:
                        cs[i], sn[i] = K.rotate(c, s, dpsi)
                    else:
                        cs[i] = math.cos(PSI[i])
                        sn[i] = math.sin(PSI[i])
        if PROFILE:
            t = K.lap(prof, K.P_MOTION, t)
        end_step(RS, acc, params)
        if grabs[0] > 0:
            for f in range(n_items):
                if taken[f] == stepno:
                    items[0, f] = pend[0, f]
                    items[1, f] = pend[1, f]
                    K.item_move(f, items[0, f], items[1, f], fg, fhead, fnext, fcell)
            grabs[0] = 0
        if PROFILE:
            K.lap(prof, K.P_END, t)
            if K.lap_keep(prof, K.P_HEAD, K.P_END, K.P_ROBOT_STEPS, n):
                prof[K.P_STEPS] += 1


@nb.njit(parallel=True, **_JIT)
def advance_batch(n_do, step0, resync, params, n_arr, B, do_log):
    """Advance every run of a batch (``B``, its :class:`swarmkit.sim.kernels.Arrays`) by ``n_do`` steps;
    runs are independent, so ``prange`` over runs."""
    no_u = np.zeros((3, 0))
    no_prof = np.zeros(0)
    for r in nb.prange(n_arr.shape[0]):
        run_steps(n_do, step0, resync, params, n_arr[r], run_view(B, r), False, no_u, do_log, no_prof)


@nb.njit(**_JIT)
def profile_batch(n_do, step0, resync, params, n_arr, B, do_log, prof):
    """:func:`advance_batch` on one thread, run by run, in the profiling copy: run ``r``'s cycles per phase
    are added to ``prof[r]`` (``2 * N_PROFILE``: :data:`swarmkit.sim.kernels.P_HEAD` ..., then their
    scratch; benchmarks/bench_phases.py)."""
    no_u = np.zeros((3, 0))
    for r in range(n_arr.shape[0]):
        run_steps(n_do, step0, resync, params, n_arr[r], run_view(B, r), False, no_u, do_log, prof[r])


@nb.njit(**_JIT)
def control_external(stepno, params, n, B, r, U):
    """Every robot's controller of run ``r`` for step ``stepno`` (exact cos/sin), commands into ``U``."""
    run_steps(1, stepno - 1, 1, params, n, run_view(B, r), True, U, False, np.zeros(0))


@nb.njit(**_JIT)
def init_batch(params, n_arr, B):
    """Controller state at t = 0 of every run (the engine has spawned the robots)."""
    for r in range(n_arr.shape[0]):
        n = n_arr[r]
        for i in range(n):
            B.I[r, K.I_ST, i] = -1
        controller_init(n, params, B.F[r], B.I[r], B.RS[r], B.rng[r])


@nb.njit(**_JIT)
def run_fitness(params, n, B, r):
    """F_g of run ``r`` now."""
    parent = np.empty(max(n, 1), np.int64)
    order = np.arange(max(n, 1))
    return fitness(n, B.F[r], B.I[r], B.RS[r], params, parent, order)


@nb.njit(**_JIT)
def batch_fitness(params, n_arr, B, out):
    """F_g of every run now."""
    m = B.F.shape[2]
    parent = np.empty(m, np.int64)
    order = np.empty(m, np.int64)
    for r in range(n_arr.shape[0]):
        for i in range(n_arr[r]):
            order[i] = i
        out[r] = fitness(n_arr[r], B.F[r], B.I[r], B.RS[r], params, parent, order)


@nb.njit(**_JIT)
def log_sample(smp, params, n, B, r, parent, order):
    """Log sample ``smp`` of run ``r``: positions, wrapped headings, states and F_g (the pymunk engine's
    log, which its Python loop writes between steps): the numba engine's :func:`log_run`."""
    log_run(smp, params, n, run_view(B, r), parent, order, np.zeros(0))
