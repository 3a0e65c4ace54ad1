"""Compiled kernels of the batched engine: sensing, controllers A/B/C, kinematics, walls, logging.

Everything here is a plain ``numba.njit(cache=True)`` function on arrays, so that the compile cost is paid
once per machine (controllers are chosen by an integer code: first-class function arguments would defeat the
cache). Tests call the small pieces (sensing, sector and bin rules, decisions) directly; the per-robot step
itself (controller, wall probes, kinematics, wall kill) is written out inside :func:`run_steps`, because numba
reference-counts the array arguments of non-trivial calls, which measured more expensive than the physics.
:mod:`swarmkit.sim.engine` owns the arrays and calls :func:`advance_batch`.

Semantics follow docs/design.md ("The original simulator, and what we keep"), with the fixes listed there (the
engine module's docstring has the list). The update is synchronous (Jacobi): every robot senses from the
positions at the start of the step and decides from its own state; integrating robot i before robot j decides
does not break this, since no controller reads another robot's state. The only shared resources inside a run
are C's nest level and food items; nest changes of one step are summed and applied at its end, and a food item
grabbed during a step is invisible to later robots of the same step (robot-index order decides a tie) and
reappears at its new place at the end of the step.

Layout (one run): ``F[field, robot]`` float64 and ``I[field, robot]`` int64 with the row indices below,
``RS[field]`` run scalars, ``stats[field]`` run counters, ``counts[action, from, to]`` with the environment as
action ``n_actions``, ``rng`` the run's xoshiro256** state.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from swarmkit.sim._rng import categorical_row, normal, randint_inclusive, uniform
from swarmkit.sim.geometry import hits_wall, in_free_space, segments_intersect

# --- physical constants of the original (docs/design.md, "The original simulator") ------------------
DT = 0.05  # s; 20 Hz
VEL_GAIN = 2.0  # 1/s: a = 2 (u - v)
LOOKAHEAD = 1.0  # s: agent-level wall kill tests old p -> p_new + v_new * 1 s
SENSE_RANGE = 1.8  # m, strict
K_R = 1.0  # lattice repulsion gain
K_A = 1e-4  # lattice attraction steepness
EQ_DIST = 1.5  # m, lattice equilibrium distance
# f_att(u) = 1 / (1 + exp(-K_A (u - W))); W puts g(EQ_DIST) = 0 (docs/design.md, "Sensing")
_W = math.log(abs(EQ_DIST / K_R - 1.0) / math.exp(-EQ_DIST * K_A)) / K_A
_EXP_KAW = math.exp(K_A * _W)  # exp(-K_A (u - W)) = _EXP_KAW * exp(-K_A u)
PARTICLE_CLIP = 1.0  # m/s per axis (box clip)
ORIENTED_CLIP = 0.5  # m/s forward speed
BOUNCE_PROBE = 1.8  # m, A's probe along v_ref
TURN_PROBE = 2.5  # m, B/C probes at psi +- 45 deg
TURN_RATE = 0.4  # rad/s, B/C response to a probe hit (v = 0)
LOG_EVERY = 10  # steps between log samples (0.5 s)
WALL_CHECK_RADIUS = 2.6  # m: segments up to this long starting in a grid cell use the cell's wall list
_SQRT_HALF = math.sqrt(0.5)
_TWO_PI = 2.0 * math.pi

# --- controller codes and packed parameters -----------------------------------------------------------
CTRL_AGGREGATION = 0
CTRL_PFSM = 1
CTRL_FORAGE = 2

P_PERIOD = 0
P_SPEED = 1
P_HEADING_NOISE = 2
P_RANDOM_PHASE = 3
P_SPEED_COUPLED = 4
P_STRAIGHT_AFTER = 5
P_FRONT_DROPOUT = 6
P_N_FOOD = 7
P_NEST_RADIUS = 8
P_FOOD_RADIUS = 9
P_NEST_INITIAL = 10
P_EXPLORE_COST = 11
P_REST_COST = 12
P_EXPLORE_P0 = 13
P_YAW_STD = 14
P_HOME_GAIN = 15
P_BIN_GAIN = 16
P_BIN_OFFSET = 17
P_TRIG_RESYNC = 18  # engine option: exact cos/sin of headings every this many steps (1: every step)
N_PARAMS = 19

# --- state layout ---------------------------------------------------------------------------------------
F_X = 0
F_Y = 1
F_VX = 2
F_VY = 3
F_PSI = 4
F_REF0 = 5  # A: v_ref x [m/s]; B, C: forward reference v_ref [m/s]
F_REF1 = 6  # A: v_ref y [m/s]; B, C: yaw-rate reference omega_ref [rad/s]
F_SREF = 7  # C: nest level at the robot's last decision
F_COS = 8  # B, C: cos of the heading (sensing and controller), kept between chunks
F_SIN = 9  # B, C: sin of the heading
NF = 10

I_ST = 0  # state of the latest decision (C: bin of the last nest decision); -1 before the first
I_TIMER = 1  # T, cycling 1..Tlim+1
I_MOVING = 2
I_ACTION = 3  # B: action in force
I_CHOOSE = 4  # C
I_EXPLORE = 5  # C
I_HOLDS = 6  # C: holds food
NI = 7

R_NEST = 0
NR = 1

S_NDEC = 0
S_NCLAMP = 1
NS = 2

G_X0 = 0
G_Y0 = 1
G_INVH = 2
G_NX = 3
G_NY = 4
G_RCHECK2 = 5
NG = 6

FRONT_NEG = 16  # sensing flag: a front detection in (-45, 0) deg only (see pfsm_state)

_JIT = {"cache": True, "error_model": "numpy"}


# --- small helpers --------------------------------------------------------------------------------------
@nb.njit(inline="always", **_JIT)
def wrap_pi(a: float) -> float:
    """Angle wrapped to (-pi, pi] (the logging convention)."""
    w = a - _TWO_PI * math.ceil((a - math.pi) / _TWO_PI)
    if w <= -math.pi:
        w += _TWO_PI
    elif w > math.pi:
        w -= _TWO_PI
    return w


@nb.njit(inline="always", **_JIT)
def lattice_gain(d: float) -> float:
    """Radial gain g(d) = f_att(d) - K_R / d of the lattice interaction; positive = towards the neighbour.

    exp(-K_A d) is evaluated by its Taylor series to 5 terms: within the sensing range K_A d <= 1.8e-4, so
    the truncation error (< 2e-21) is far below double rounding, at a fraction of the cost of ``math.exp``.
    Beyond 10 m (never used by the engine) it falls back to ``math.exp``.
    """
    z = K_A * d
    if z < 1e-3:
        e = 1.0 - z * (1.0 - z * (0.5 - z * (1.0 / 6.0 - z * (1.0 / 24.0))))
    else:
        e = math.exp(-z)
    return 1.0 / (1.0 + _EXP_KAW * e) - K_R / d


@nb.njit(inline="always", **_JIT)
def sector_code(f: float, l: float) -> int:
    """Sector bit of a neighbour at body-frame offset (forward f, left l).

    Front (8) is |bearing| < 45 deg, i.e. f > |l|; +90 deg (4): l > |f|; back (2): -f > |l|; -90 deg (1):
    -l > |f|. Exact 45-degree boundaries belong to no sector, as in the original. A front detection in
    (-45, 0) deg returns :data:`FRONT_NEG` instead of 8, so that :func:`pfsm_state` can apply the optional
    drop-out of the original's bug.
    """
    af = abs(f)
    al = abs(l)
    # Branch-free (the four sectors exclude each other): in an aggregate a neighbour's sector is close to
    # random, so branches on it mispredict; the same comparisons give the same code.
    front = int(f > al)
    return (
        front * (8 + (FRONT_NEG - 8) * (1 - int(l >= 0.0)))
        + 4 * int(l > af)
        + 2 * int(-f > al)
        + int(-l > af)
    )


@nb.njit(inline="always", **_JIT)
def pfsm_state(code: int, dropout: float, rng: np.ndarray) -> int:
    """The B1/B2 state (0..15) from sensed sector bits.

    A front detection made only in (-45, 0) deg is lost with probability ``dropout``: 0 gives the symmetric
    sector of the fix; the original lost it about half the time (uninitialised memory).
    """
    s = code & 15
    if (code & FRONT_NEG) != 0 and (s & 8) == 0:
        if dropout <= 0.0 or uniform(rng) >= dropout:
            s |= 8
    return s


@nb.njit(**_JIT)
def forage_bin(delta: float, gain: float, offset: float, n_states: int) -> int:
    """C's state: s = floor(clip(gain * delta + offset, 0, n_states - 1)) (original: 3, 15, 29)."""
    v = gain * delta + offset
    if v < 0.0:
        v = 0.0
    top = float(n_states - 1)
    if v > top:
        v = top
    return int(math.floor(v))


@nb.njit(**_JIT)
def timer_advance(t: int, period: int) -> int:
    """The original's counter: T cycles 1..Tlim+1 with Tlim = period - 1, so T == 1 every ``period`` steps."""
    return 1 if t > period - 1 else t + 1


# --- sensing --------------------------------------------------------------------------------------------
@nb.njit(inline="always", **_JIT)
def sort_by_x(x, n, order):
    """Sort ``order[:n]`` (a permutation of 0..n-1) by (x, index), in place.

    Insertion sort: between steps robots move a few centimetres, so the previous step's order is almost
    sorted and this costs about n comparisons. The (x, index) key makes the result unique, so it does not
    depend on the order it started from (results stay independent of chunking).
    """
    for p in range(1, n):
        j = order[p]
        xj = x[j]
        q = p - 1
        while q >= 0 and (x[order[q]] > xj or (x[order[q]] == xj and order[q] > j)):
            order[q + 1] = order[q]
            q -= 1
        order[q + 1] = j


@nb.njit(inline="always", **_JIT)
def sense_neighbours(x, y, n, cnt, lgx, lgy, order):
    """Neighbour counts and global-frame lattice vectors L of robots 0..n-1.

    L_i = (1 + 1/n_i) * sum_j g(d_ij) (dx, dy) / d_ij over neighbours d_ij < 1.8 m (strict). A coincident
    pair (d = 0, measure zero) counts as neighbours but adds nothing to L (its bearing is undefined).
    Pairs are found by a sweep over robots sorted by x (``order``, kept between calls; see
    :func:`sort_by_x`): only pairs less than 1.8 m apart in x are looked at.
    """
    r2 = SENSE_RANGE * SENSE_RANGE
    sort_by_x(x, n, order)
    for i in range(n):
        cnt[i] = 0
        lgx[i] = 0.0
        lgy[i] = 0.0
    for p in range(n):
        i = order[p]
        xi = x[i]
        yi = y[i]
        for q in range(p + 1, n):
            j = order[q]
            dx = x[j] - xi
            if dx >= SENSE_RANGE:
                break
            dy = y[j] - yi
            d2 = dx * dx + dy * dy
            if d2 < r2:
                cnt[i] += 1
                cnt[j] += 1
                if d2 > 0.0:
                    d = math.sqrt(d2)
                    g = lattice_gain(d) / d
                    gx = g * dx
                    gy = g * dy
                    lgx[i] += gx
                    lgy[i] += gy
                    lgx[j] -= gx
                    lgy[j] -= gy
    for i in range(n):
        if cnt[i] > 0:
            f = 1.0 + 1.0 / cnt[i]
            lgx[i] *= f
            lgy[i] *= f


@nb.njit(inline="always", **_JIT)
def sense_pfsm(x, y, c, s, n, cnt, lgx, lgy, code, order):
    """As :func:`sense_neighbours`, plus each robot's sector bits (``code``, see :func:`sector_code`).

    ``c``, ``s`` are cos and sin of the headings; body-frame offsets replace the original's atan2 bearings
    (same sectors, no trigonometry per pair).
    """
    r2 = SENSE_RANGE * SENSE_RANGE
    sort_by_x(x, n, order)
    for i in range(n):
        cnt[i] = 0
        lgx[i] = 0.0
        lgy[i] = 0.0
        code[i] = 0
    for p in range(n):
        i = order[p]
        xi = x[i]
        yi = y[i]
        ci = c[i]
        si = s[i]
        for q in range(p + 1, n):
            j = order[q]
            dx = x[j] - xi
            if dx >= SENSE_RANGE:
                break
            dy = y[j] - yi
            d2 = dx * dx + dy * dy
            if d2 < r2:
                cnt[i] += 1
                cnt[j] += 1
                if d2 > 0.0:
                    d = math.sqrt(d2)
                    g = lattice_gain(d) / d
                    gx = g * dx
                    gy = g * dy
                    lgx[i] += gx
                    lgy[i] += gy
                    lgx[j] -= gx
                    lgy[j] -= gy
                code[i] |= sector_code(ci * dx + si * dy, ci * dy - si * dx)
                code[j] |= sector_code(-(c[j] * dx + s[j] * dy), s[j] * dx - c[j] * dy)
    for i in range(n):
        if cnt[i] > 0:
            f = 1.0 + 1.0 / cnt[i]
            lgx[i] *= f
            lgy[i] *= f


# --- walls ----------------------------------------------------------------------------------------------
@nb.njit(inline="always", **_JIT)
def cell_range(px, py, gm, cptr):
    """(start, end) of the wall list of the grid cell holding p, or (-1, -1) when p is outside the grid.

    The list holds every wall within WALL_CHECK_RADIUS of any point of the cell (see wallgrid.wall_grid).
    """
    fx = (px - gm[G_X0]) * gm[G_INVH]
    fy = (py - gm[G_Y0]) * gm[G_INVH]
    if fx >= 0.0 and fy >= 0.0 and fx < gm[G_NX] and fy < gm[G_NY]:
        cell = int(fy) * int(gm[G_NX]) + int(fx)
        return cptr[cell], cptr[cell + 1]
    return -1, -1


@nb.njit(**_JIT)
def seg_hits_cell(px, py, qx, qy, walls, n_walls, cidx, a0, a1, rc2):
    """Whether segment p-q hits a wall, testing only the cell list ``cidx[a0:a1]`` of p's cell when the
    segment is no longer than the list's reach (an exact restriction), else all walls."""
    dx = qx - px
    dy = qy - py
    if a0 >= 0 and dx * dx + dy * dy <= rc2:
        for k in range(a0, a1):
            w = cidx[k]
            if segments_intersect(px, py, qx, qy, walls[w, 0], walls[w, 1], walls[w, 2], walls[w, 3]):
                return True
        return False
    return hits_wall(px, py, qx, qy, walls, n_walls)


@nb.njit(**_JIT)
def seg_hits(px, py, qx, qy, walls, n_walls, gm, cptr, cidx):
    """Whether segment p-q hits a wall (:func:`geometry.hits_wall`, using the wall grid)."""
    a0, a1 = cell_range(px, py, gm, cptr)
    return seg_hits_cell(px, py, qx, qy, walls, n_walls, cidx, a0, a1, gm[G_RCHECK2])


# --- decisions (one robot; called only at decision events) ----------------------------------------------
@nb.njit(inline="always", **_JIT)
def decide_aggregation(i, s, clamped, F, I, params, counts, stats, rng, policy, rcounts):
    """Case A's decision in state ``s`` (docs/design.md, "Controllers"): count the transition from the
    previous decision's state (action 0 if moving, else the environment; a first decision is not counted),
    then move (with probability policy[i, s, 0], the robot's own policy) or stop. ``rcounts`` (None: off)
    also counts the transition per robot, ``rcounts[i]``."""
    na = policy.shape[2]
    if clamped:
        stats[S_NCLAMP] += 1
    s_old = I[I_ST, i]
    I[I_ST, i] = s
    stats[S_NDEC] += 1
    if s_old >= 0:
        a = 0 if I[I_MOVING, i] != 0 else na
        counts[a, s_old, s] += 1
        if rcounts is not None and i < rcounts.shape[0]:
            rcounts[i, a, s_old, s] += 1
    if uniform(rng) < policy[i, s, 0]:
        if I[I_MOVING, i] != 0:
            theta = math.atan2(F[F_REF1, i], F[F_REF0, i]) + params[P_HEADING_NOISE] * normal(rng)
        else:
            theta = _TWO_PI * uniform(rng)
        F[F_REF0, i] = params[P_SPEED] * math.cos(theta)
        F[F_REF1, i] = params[P_SPEED] * math.sin(theta)
        I[I_MOVING, i] = 1
    else:
        F[F_REF0, i] = 0.0
        F[F_REF1, i] = 0.0
        I[I_MOVING, i] = 0


@nb.njit(inline="always", **_JIT)
def decide_pfsm(i, s, F, I, params, yaw, counts, stats, rng, policy, rcounts):
    """B1/B2's decision in state ``s`` (docs/design.md): count the transition under the action in force (the
    environment if not moving; a first decision is not counted), then draw a new action from row s of the
    robot's own policy ``policy[i]``. ``rcounts`` (None: off) also counts it per robot, ``rcounts[i]``."""
    na = policy.shape[2]
    s_old = I[I_ST, i]
    I[I_ST, i] = s
    stats[S_NDEC] += 1
    if s_old >= 0:
        ac = I[I_ACTION, i] if I[I_MOVING, i] != 0 else na
        counts[ac, s_old, s] += 1
        if rcounts is not None and i < rcounts.shape[0]:
            rcounts[i, ac, s_old, s] += 1
    a = categorical_row(rng, policy, i, s)
    I[I_ACTION, i] = a
    w = yaw[a]
    F[F_REF0, i] = params[P_SPEED] * abs(w) if params[P_SPEED_COUPLED] != 0.0 else params[P_SPEED]
    F[F_REF1, i] = w


@nb.njit(inline="always", **_JIT)
def decide_forage(i, nest0, F, I, params, counts, stats, rng, policy, rcounts):
    """C's decision at the nest (docs/design.md): bin the nest's change since the robot's last decision, count
    the transition (action 0 if the previous decision was explore, else the environment; a first decision is
    not counted), remember the nest level and draw explore ~ Bernoulli(policy[i, s, 0]). ``rcounts`` (None:
    off) also counts it per robot."""
    ns = policy.shape[1]
    na = policy.shape[2]
    I[I_CHOOSE, i] = 1
    s = forage_bin(nest0 - F[F_SREF, i], params[P_BIN_GAIN], params[P_BIN_OFFSET], ns)
    s_old = I[I_ST, i]
    I[I_ST, i] = s
    stats[S_NDEC] += 1
    if s_old >= 0:
        a = 0 if I[I_EXPLORE, i] != 0 else na
        counts[a, s_old, s] += 1
        if rcounts is not None and i < rcounts.shape[0]:
            rcounts[i, a, s_old, s] += 1
    F[F_SREF, i] = nest0
    I[I_EXPLORE, i] = 1 if uniform(rng) < policy[i, s, 0] else 0


@nb.njit(**_JIT)
def respawn_food(rng, sbox, walls, n_walls, reach):
    """A point uniform in the spawn box and in free space (the original's immediate food respawn)."""
    x = 0.0
    y = 0.0
    for _ in range(1_000_000):
        x = sbox[0] + (sbox[1] - sbox[0]) * uniform(rng)
        y = sbox[2] + (sbox[3] - sbox[2]) * uniform(rng)
        if in_free_space(x, y, walls, n_walls, reach):
            break
    return x, y


# --- headings' cos and sin -----------------------------------------------------------------------------
TRIG_SMALL = 0.05  # rad: heading steps below this rotate (cos, sin) by a Taylor series instead of cos/sin


@nb.njit(inline="always", **_JIT)
def rotate(c, s, d):
    """(cos, sin) of psi + d from those of psi, for |d| < TRIG_SMALL: Taylor series of cos d and sin d to
    d^8 and d^9 (truncation below 3e-20), then a rotation. Why: cos and sin of every heading every step
    measured about a quarter of B's step cost; this is a few multiplications. It is not bit-identical to
    cos(psi + d): the engine uses it only when asked (``trig_resync`` > 1) and recomputes exactly every
    ``trig_resync`` steps, so the drift stays at rounding level (~1e-15)."""
    d2 = d * d
    cd = 1.0 - d2 * (0.5 - d2 * (1.0 / 24.0 - d2 * (1.0 / 720.0 - d2 * (1.0 / 40320.0))))
    sd = d * (1.0 - d2 * (1.0 / 6.0 - d2 * (1.0 / 120.0 - d2 * (1.0 / 5040.0 - d2 * (1.0 / 362880.0)))))
    return c * cd - s * sd, s * cd + c * sd


# --- food grid (C) --------------------------------------------------------------------------------------
FOOD_GRID_MAX = 64  # cells per side at most (the cell grows beyond the pick-up radius in huge boxes)


@nb.njit(inline="always", **_JIT)
def food_cell(px, py, fg):
    """(ix, iy) of point p in the food grid ``fg`` = (x0, y0, 1/h, nx, ny), unclipped."""
    return int(math.floor((px - fg[0]) * fg[2])), int(math.floor((py - fg[1]) * fg[2]))


@nb.njit(inline="always", **_JIT)
def food_insert(f, px, py, fg, head, nxt, fcell):
    """Put food item ``f`` at p into its grid cell's list (clipped to the grid: items never lie outside)."""
    ix, iy = food_cell(px, py, fg)
    nx = int(fg[3])
    ix = min(max(ix, 0), nx - 1)
    iy = min(max(iy, 0), int(fg[4]) - 1)
    c = iy * nx + ix
    fcell[f] = c
    nxt[f] = head[c]
    head[c] = f


@nb.njit(inline="always", **_JIT)
def food_grid_build(fx, fy, n_food, sbox, rf, fg, head, nxt, fcell):
    """A uniform grid over the food items and the spawn box (where respawned items land), cells a little
    larger than the pick-up radius ``rf``: an item within ``rf`` of a robot lies in the robot's cell or one
    of its 8 neighbours, so :func:`food_first` looks at those only (an exact restriction).

    Why: C's explorers test every item every step (100 items), which measured about half of C's step cost.
    ``head`` has FOOD_GRID_MAX**2 entries; ``nxt``/``fcell`` one per item.
    """
    x0 = sbox[0]
    x1 = sbox[1]
    y0 = sbox[2]
    y1 = sbox[3]
    for f in range(n_food):
        x0 = min(x0, fx[f])
        x1 = max(x1, fx[f])
        y0 = min(y0, fy[f])
        y1 = max(y1, fy[f])
    # 1e-9 margin: a pair closer than rf stays within one cell even after rounding of the cell indices
    h = max(rf * (1.0 + 1e-9), (x1 - x0) / (FOOD_GRID_MAX - 1), (y1 - y0) / (FOOD_GRID_MAX - 1), 1e-9)
    fg[0] = x0
    fg[1] = y0
    fg[2] = 1.0 / h
    fg[3] = min(int((x1 - x0) / h) + 1, FOOD_GRID_MAX)
    fg[4] = min(int((y1 - y0) / h) + 1, FOOD_GRID_MAX)
    for c in range(int(fg[3]) * int(fg[4])):
        head[c] = -1
    for f in range(n_food - 1, -1, -1):
        food_insert(f, fx[f], fy[f], fg, head, nxt, fcell)


@nb.njit(inline="always", **_JIT)
def food_move(f, px, py, fg, head, nxt, fcell):
    """Move item ``f`` to p: unlink it from its cell's list, insert it in the new cell's."""
    c = fcell[f]
    if head[c] == f:
        head[c] = nxt[f]
    else:
        g = head[c]
        while nxt[g] != f:
            g = nxt[g]
        nxt[g] = nxt[f]
    food_insert(f, px, py, fg, head, nxt, fcell)


@nb.njit(inline="always", **_JIT)
def food_first(x, y, fx, fy, rf2, taken, stepno, fg, head, nxt):
    """The lowest-indexed item within the pick-up range (d^2 < rf2) not taken this step, or -1: the same
    item as a scan of the whole list in index order, testing the 3 x 3 cells around the robot only."""
    ix, iy = food_cell(x, y, fg)
    nx = int(fg[3])
    best = -1
    for cy in range(max(iy - 1, 0), min(iy + 1, int(fg[4]) - 1) + 1):
        for cx in range(max(ix - 1, 0), min(ix + 1, nx - 1) + 1):
            f = head[cy * nx + cx]
            while f >= 0:
                if best < 0 or f < best:
                    fdx = fx[f] - x
                    fdy = fy[f] - y
                    if fdx * fdx + fdy * fdy < rf2 and taken[f] != stepno:
                        best = f
                f = nxt[f]
    return best


# --- fitness --------------------------------------------------------------------------------------------
@nb.njit(**_JIT)
def _find(parent, i):
    while parent[i] != i:
        parent[i] = parent[parent[i]]
        i = parent[i]
    return i


@nb.njit(**_JIT)
def n_clusters(x, y, n, parent, order):
    """Connected components of the graph 'distance < 1.8 m' (strict) over robots 0..n-1 (union-find over
    the pairs of an x-sorted sweep, as in :func:`sense_neighbours`)."""
    r2 = SENSE_RANGE * SENSE_RANGE
    sort_by_x(x, n, order)
    for i in range(n):
        parent[i] = i
    comps = n
    for p in range(n):
        i = order[p]
        xi = x[i]
        yi = y[i]
        for q in range(p + 1, n):
            j = order[q]
            dx = x[j] - xi
            if dx >= SENSE_RANGE:
                break
            dy = y[j] - yi
            if dx * dx + dy * dy < r2:
                ri = _find(parent, i)
                rj = _find(parent, j)
                if ri != rj:
                    parent[ri] = rj
                    comps -= 1
    return comps


@nb.njit(**_JIT)
def run_fitness(ctrl, params, n, F, RS, parent, order):
    """F_g of one run now: n / clusters, or for foraging the nest level minus its initial value."""
    if ctrl == CTRL_FORAGE:
        return RS[R_NEST] - params[P_NEST_INITIAL]
    return n / n_clusters(F[F_X], F[F_Y], n, parent, order)


@nb.njit(**_JIT)
def batch_fitness(ctrl, params, n_arr, F, RS, out):
    """F_g of every run now."""
    parent = np.empty(F.shape[2], np.int64)
    order = np.empty(F.shape[2], np.int64)
    for r in range(n_arr.shape[0]):
        for i in range(n_arr[r]):
            order[i] = i
        out[r] = run_fitness(ctrl, params, n_arr[r], F[r], RS[r], parent, order)


# --- initialisation -------------------------------------------------------------------------------------
@nb.njit(**_JIT)
def init_run(ctrl, params, n, F, I, RS, rng):
    """Controller state at t = 0, drawn from the run's engine generator (timer phases, C's ``explore``)."""
    period = int(params[P_PERIOD])
    random_phase = params[P_RANDOM_PHASE] != 0.0
    for i in range(n):
        I[I_ST, i] = -1
        I[I_TIMER, i] = randint_inclusive(rng, period - 1) if random_phase else 0
        I[I_MOVING, i] = 0
        I[I_ACTION, i] = 0
        I[I_CHOOSE, i] = 0
        I[I_HOLDS, i] = 0
        I[I_EXPLORE, i] = 0
        F[F_VX, i] = 0.0
        F[F_VY, i] = 0.0
        F[F_REF0, i] = 0.0
        F[F_REF1, i] = 0.0
        F[F_SREF, i] = 0.0
        if ctrl == CTRL_FORAGE:
            I[I_EXPLORE, i] = 1 if uniform(rng) < params[P_EXPLORE_P0] else 0
            F[F_SREF, i] = params[P_NEST_INITIAL]
            F[F_REF0, i] = params[P_SPEED]
    RS[R_NEST] = params[P_NEST_INITIAL] if ctrl == CTRL_FORAGE else 0.0


@nb.njit(**_JIT)
def init_batch(ctrl, params, n_arr, F, I, RS, rng):
    for r in range(n_arr.shape[0]):
        init_run(ctrl, params, n_arr[r], F[r], I[r], RS[r], rng[r])


# --- the step loop --------------------------------------------------------------------------------------
@nb.njit(**_JIT)
def run_steps(
    n_do,
    step0,
    ctrl,
    oriented,
    params,
    yaw,
    n,
    F,
    I,
    RS,
    stats,
    counts,
    rng,
    policy,
    walls,
    n_walls,
    gm,
    cptr,
    cidx,
    sbox,
    reach,
    food,
    taken,
    n_food,
    do_log,
    lx,
    ly,
    lh,
    ls,
    lf,
    external,
    U,
    rcounts=None,
    hist=None,
):
    """Advance one run by ``n_do`` steps (steps ``step0 + 1 .. step0 + n_do``), logging every 10th step
    (F_g into ``lf`` while it has room; the robots into ``lx``..``ls`` only while they have room, so
    zero-length robot logs give the engine's fitness-only mode).

    Per step: sense all robots from the positions at the start of the step; then, robot by robot, run the
    controller and (``external=False``, the numba engine) integrate it with the original's kinematics and
    1 s look-ahead wall kill (docs/fidelity.md, the wall rows). Fusing the two loops is still a synchronous
    update, because a controller reads only its own robot's state and the sensing results (C's nest level is
    read as at the start of the step; its changes and food grabs are applied at the end of the step).

    ``external=True`` (the pymunk engine, :mod:`swarmkit.sim.rigid`, one step per call, ``do_log=False``):
    nothing moves; each robot's commanded global velocity and heading change of the step go to
    ``U[0:3, i]`` (ux, uy, dpsi) for the other physics to apply. So both engines run this one controller
    code: a case's behaviour is written once.

    The per-robot code is written out here rather than in helper functions: numba reference-counts array
    arguments of non-trivial calls, which cost more than the physics (measured ~50 ns per call).

    ``policy`` is per robot, (n_robots, n_states, n_actions); ``rcounts`` (optional, (n_robots, n_actions + 1,
    n_states, n_states); None or 0 robots: off) receives each robot's own transition counts (online learning,
    :mod:`swarmkit.online`). ``hist`` (optional, (n_samples, n_states); None or 0 samples: off) receives, at
    every log instant while it has room, the number of robots in each state (robots without a state yet are
    not counted): Model 1's samples without the per-robot log (the hybrid evolution).
    """
    wi = np.zeros((3, n), np.int64)  # neighbour counts, sector codes, x-sort order (kept between steps)
    wi[2] = np.arange(n)
    wf = np.zeros((4, n))  # lattice x, y; cos and sin of the heading
    wf[2] = 1.0
    parent = np.empty(n, np.int64)
    pend = np.empty((2, max(n_food, 1)))
    X = F[F_X]
    Y = F[F_Y]
    VX = F[F_VX]
    VY = F[F_VY]
    PSI = F[F_PSI]
    REF0 = F[F_REF0]
    REF1 = F[F_REF1]
    ST = I[I_ST]
    TIMER = I[I_TIMER]
    MOVING = I[I_MOVING]
    CHOOSE = I[I_CHOOSE]
    EXPLORE = I[I_EXPLORE]
    HOLDS = I[I_HOLDS]
    cnt = wi[0]
    code = wi[1]
    order = wi[2]
    lgx = wf[0]
    lgy = wf[1]
    cs = F[F_COS]
    sn = F[F_SIN]
    resync = int(params[P_TRIG_RESYNC])
    ns = policy.shape[1]
    FOODX = food[0]
    FOODY = food[1]
    period = int(params[P_PERIOD])
    speed = params[P_SPEED]
    straight_after = params[P_STRAIGHT_AFTER]
    dropout = params[P_FRONT_DROPOUT]
    nest_r = params[P_NEST_RADIUS]
    home_gain = params[P_HOME_GAIN]
    rf2 = params[P_FOOD_RADIUS] * params[P_FOOD_RADIUS]
    rturn = TURN_PROBE * _SQRT_HALF
    rc2 = gm[G_RCHECK2]
    fg = np.zeros(5)
    fhead = np.empty(FOOD_GRID_MAX * FOOD_GRID_MAX if n_food > 0 else 0, np.int64)
    fnext = np.empty(max(n_food, 1), np.int64)
    fcell = np.empty(max(n_food, 1), np.int64)
    if n_food > 0:
        food_grid_build(FOODX, FOODY, n_food, sbox, params[P_FOOD_RADIUS], fg, fhead, fnext, fcell)
    for k in range(n_do):
        stepno = step0 + k + 1
        if oriented and (resync <= 1 or external or (stepno - 1) % resync == 0):
            for i in range(n):
                cs[i] = math.cos(PSI[i])
                sn[i] = math.sin(PSI[i])
        if ctrl == CTRL_PFSM:
            sense_pfsm(X, Y, cs, sn, n, cnt, lgx, lgy, code, order)
        else:
            sense_neighbours(X, Y, n, cnt, lgx, lgy, order)
        nest0 = RS[R_NEST]
        dn = 0.0
        ngrab = 0
        for i in range(n):
            x = X[i]
            y = Y[i]
            c = cs[i]
            s = sn[i]
            a0, a1 = cell_range(x, y, gm, cptr)
            t = TIMER[i]
            ux = 0.0
            uy = 0.0
            dpsi = 0.0
            if ctrl == CTRL_AGGREGATION:
                kk = cnt[i]
                st = kk if kk < ns else ns - 1
                if st != ST[i] or t == 1:
                    decide_aggregation(i, st, kk >= ns, F, I, params, counts, stats, rng, policy, rcounts)
                TIMER[i] = timer_advance(t, period)
                # wall_avoidance_bounce: probe 1.8 m along v_ref (+x when v_ref = 0: atan2(0, 0) = 0)
                vx = REF0[i]
                vy = REF1[i]
                mag = math.sqrt(vx * vx + vy * vy)
                if mag > 0.0:
                    ex = BOUNCE_PROBE * vx / mag
                    ey = BOUNCE_PROBE * vy / mag
                else:
                    ex = BOUNCE_PROBE
                    ey = 0.0
                hit = False
                if a0 < 0:
                    hit = hits_wall(x, y, x + ex, y + ey, walls, n_walls)
                else:  # probe (1.8 m) shorter than the cell list's reach: the list is exact
                    for kw in range(a0, a1):
                        w = cidx[kw]
                        if segments_intersect(
                            x, y, x + ex, y + ey, walls[w, 0], walls[w, 1], walls[w, 2], walls[w, 3]
                        ):
                            hit = True
                            break
                if hit:
                    theta = _TWO_PI * uniform(rng)
                    vx = mag * math.cos(theta)
                    vy = mag * math.sin(theta)
                    REF0[i] = vx
                    REF1[i] = vy
                    MOVING[i] = 0
                ux = min(max(lgx[i] + vx, -PARTICLE_CLIP), PARTICLE_CLIP)
                uy = min(max(lgy[i] + vy, -PARTICLE_CLIP), PARTICLE_CLIP)
            else:
                lbx = c * lgx[i] + s * lgy[i]
                if ctrl == CTRL_PFSM:
                    st = pfsm_state(code[i], dropout, rng)
                    if st != ST[i] or t == 1:
                        decide_pfsm(i, st, F, I, params, yaw, counts, stats, rng, policy, rcounts)
                    if straight_after >= 0.0 and t > straight_after:
                        REF1[i] = 0.0
                    TIMER[i] = timer_advance(t, period)
                    v = REF0[i] + lbx
                    w = REF1[i] + (c * lgy[i] - s * lgx[i])
                    MOVING[i] = 1
                else:
                    r = math.sqrt(x * x + y * y)
                    home_w = 0.0
                    if CHOOSE[i] == 0 or EXPLORE[i] == 0 or HOLDS[i] != 0:
                        home_w = home_gain * wrap_pi(math.atan2(-y, -x) - PSI[i])
                    if CHOOSE[i] == 0:
                        REF0[i] = r
                        REF1[i] = home_w
                        if r < nest_r:
                            decide_forage(i, nest0, F, I, params, counts, stats, rng, policy, rcounts)
                    if EXPLORE[i] != 0:
                        if t == 1:
                            REF0[i] = speed
                            REF1[i] = wrap_pi(params[P_YAW_STD] * normal(rng))
                            dn -= params[P_EXPLORE_COST]
                        if HOLDS[i] != 0:
                            REF0[i] = r
                            REF1[i] = home_w
                            if r < nest_r:
                                dn += 1.0
                                HOLDS[i] = 0
                                CHOOSE[i] = 0
                                t = 1
                        else:
                            f = food_first(x, y, FOODX, FOODY, rf2, taken, stepno, fg, fhead, fnext)
                            if f >= 0:
                                HOLDS[i] = 1
                                taken[f] = stepno
                                px, py = respawn_food(rng, sbox, walls, n_walls, reach)
                                pend[0, f] = px
                                pend[1, f] = py
                                ngrab += 1
                    else:
                        REF0[i] = r
                        REF1[i] = home_w
                        if t == 1:
                            CHOOSE[i] = 0
                        if r < nest_r:
                            dn -= params[P_REST_COST]
                    TIMER[i] = timer_advance(t, period)
                    v = lbx + REF0[i]
                    w = REF1[i]
                # wall_avoidance_turn: probes of 2.5 m at psi + 45 deg and psi - 45 deg
                if a0 < 0 or a1 > a0:
                    lx1 = x + rturn * (c - s)
                    ly1 = y + rturn * (s + c)
                    lx2 = x + rturn * (c + s)
                    ly2 = y + rturn * (s - c)
                    hit = False
                    if a0 < 0:
                        hit = hits_wall(x, y, lx1, ly1, walls, n_walls) or hits_wall(
                            x, y, lx2, ly2, walls, n_walls
                        )
                    else:  # probes (2.5 m) shorter than the cell list's reach: the list is exact
                        for kw in range(a0, a1):
                            wk = cidx[kw]
                            wx0 = walls[wk, 0]
                            wy0 = walls[wk, 1]
                            wx1 = walls[wk, 2]
                            wy1 = walls[wk, 3]
                            if segments_intersect(x, y, lx1, ly1, wx0, wy0, wx1, wy1) or segments_intersect(
                                x, y, lx2, ly2, wx0, wy0, wx1, wy1
                            ):
                                hit = True
                                break
                    if hit:
                        v = 0.0
                        w = TURN_RATE
                v = min(max(v, -ORIENTED_CLIP), ORIENTED_CLIP)
                ux = v * c
                uy = v * s
                dpsi = w * DT
            if external:  # another engine integrates the commands (swarmkit.sim.rigid)
                U[0, i] = ux
                U[1, i] = uy
                U[2, i] = dpsi
                continue
            # kinematics and the 1 s look-ahead wall kill (docs/design.md, "Time and motion", "Walls")
            vx = VX[i]
            vy = VY[i]
            ax = VEL_GAIN * (ux - vx)
            ay = VEL_GAIN * (uy - vy)
            vxn = vx + ax * DT
            vyn = vy + ay * DT
            xn = x + vxn * DT + 0.5 * ax * DT * DT
            yn = y + vyn * DT + 0.5 * ay * DT * DT
            qx = xn + vxn * LOOKAHEAD
            qy = yn + vyn * LOOKAHEAD
            hit = False
            if a0 < 0 or a1 > a0:
                ddx = qx - x
                ddy = qy - y
                if a0 < 0 or ddx * ddx + ddy * ddy > rc2:
                    hit = hits_wall(x, y, qx, qy, walls, n_walls)
                else:
                    for kw in range(a0, a1):
                        wk = cidx[kw]
                        if segments_intersect(
                            x, y, qx, qy, walls[wk, 0], walls[wk, 1], walls[wk, 2], walls[wk, 3]
                        ):
                            hit = True
                            break
            elif (qx - x) * (qx - x) + (qy - y) * (qy - y) > rc2:
                hit = hits_wall(x, y, qx, qy, walls, n_walls)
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
                    if abs(dpsi) < TRIG_SMALL:
                        cs[i], sn[i] = rotate(c, s, dpsi)
                    else:
                        cs[i] = math.cos(PSI[i])
                        sn[i] = math.sin(PSI[i])
        if ctrl == CTRL_FORAGE:
            RS[R_NEST] = nest0 + dn
            if ngrab > 0:
                for f in range(n_food):
                    if taken[f] == stepno:
                        FOODX[f] = pend[0, f]
                        FOODY[f] = pend[1, f]
                        food_move(f, FOODX[f], FOODY[f], fg, fhead, fnext, fcell)
        if do_log and stepno % LOG_EVERY == 0:
            smp = stepno // LOG_EVERY - 1
            if smp < lf.shape[0]:
                if smp < lx.shape[0]:  # per-robot log (empty in the fitness-only mode)
                    for i in range(n):
                        lx[smp, i] = X[i]
                        ly[smp, i] = Y[i]
                        lh[smp, i] = wrap_pi(PSI[i])
                        ls[smp, i] = ST[i]
                if hist is not None and smp < hist.shape[0]:  # per-sample state histogram
                    for i in range(n):
                        if ST[i] >= 0:
                            hist[smp, ST[i]] += 1
                lf[smp] = run_fitness(ctrl, params, n, F, RS, parent, order)


@nb.njit(parallel=True, **_JIT)
def advance_batch(
    n_do,
    step0,
    ctrl,
    oriented,
    params,
    yaw,
    n_arr,
    F,
    I,
    RS,
    stats,
    counts,
    rng,
    policy,
    walls,
    n_walls,
    gm,
    cptr,
    cidx,
    sbox,
    reach,
    food,
    taken,
    n_food,
    do_log,
    lx,
    ly,
    lh,
    ls,
    lf,
    rcounts,
    hist,
):
    """Advance every run of a batch by ``n_do`` steps; runs are independent, so ``prange`` over runs.

    ``rcounts`` is (n_runs, max_robots, n_actions + 1, n_states, n_states), per-robot counts, or has 0
    robots (off); ``hist`` is (n_runs, n_samples, n_states), the per-sample state histograms, or has 0
    samples (off).
    """
    no_u = np.zeros((3, 0))
    for r in nb.prange(n_arr.shape[0]):
        run_steps(
            n_do,
            step0,
            ctrl,
            oriented,
            params,
            yaw,
            n_arr[r],
            F[r],
            I[r],
            RS[r],
            stats[r],
            counts[r],
            rng[r],
            policy[r],
            walls[r],
            n_walls[r],
            gm[r],
            cptr[r],
            cidx[r],
            sbox[r],
            reach[r],
            food[r],
            taken[r],
            n_food,
            do_log,
            lx[r],
            ly[r],
            lh[r],
            ls[r],
            lf[r],
            False,
            no_u,
            rcounts[r],
            hist[r],
        )
