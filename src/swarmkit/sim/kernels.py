"""Compiled building blocks of the engines: physics constants, the run layout, sensing, walls, items, fitness.

Nothing here knows a case study: a case's controller (its sensing hook, decision and motion reference, see
:class:`swarmkit.sim.controller.Controller`) and its fitness are compiled functions of the case's own module,
and :mod:`swarmkit.sim.compose` composes them with the step loop (:mod:`swarmkit.sim.loop`) into one kernel
per (controller, fitness). The functions here are what those controllers and the loop share: plain
``numba.njit(cache=True)`` functions on arrays, most ``inline="always"`` because numba reference-counts the
array arguments of a real call, which measured more expensive than the physics (~50 ns per call).

Semantics follow docs/design.md ("The original simulator, and what we keep"), with the fixes listed there (the
engine module's docstring has the list).

Layout (one run): ``F[field, robot]`` float64 and ``I[field, robot]`` int64. The engine owns the first rows
(below); a controller's own fields follow (``F_FREE``, ``I_FREE`` onwards: the controller module names them).
``RS[field]`` are the controller's run scalars, ``stats[field]`` run counters (decisions first, then the
controller's), ``counts[action, from, to]`` the transition counts with the environment as action
``n_actions``, ``rng`` the run's xoshiro256** state, and :class:`World` the run's walls and items.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb
import numpy as np
from llvmlite import ir
from numba.core import cgutils, types
from numba.extending import intrinsic

from swarmkit.sim._rng import uniform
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
BOUNCE_PROBE = 1.8  # m, the aggregation controller's probe along v_ref
TURN_PROBE = 2.5  # m, the oriented controllers' probes at psi +- 45 deg
TURN_RATE = 0.4  # rad/s, their response to a probe hit (v = 0)
LOG_EVERY = 10  # steps between log samples (0.5 s)
WALL_CHECK_RADIUS = 2.6  # m: segments up to this long starting in a grid cell use the cell's wall list
SQRT_HALF = math.sqrt(0.5)
TWO_PI = 2.0 * math.pi

# --- the engine's rows of the run layout ----------------------------------------------------------------
F_X = 0
F_Y = 1
F_VX = 2
F_VY = 3
F_PSI = 4
F_COS = 5  # oriented agents: cos of the heading (sensing and controller), kept between chunks
F_SIN = 6  # oriented agents: sin of the heading
F_FREE = 7  # first float row of a controller's own fields

I_ST = 0  # local state of the latest decision (logged; Model 1's input); -1 before the first
I_MOVING = 1  # 1 while a move is in force; the engines clear it when a wall stops the robot
I_FREE = 2  # first int row of a controller's own fields

S_NDEC = 0  # decisions so far (each robot's first one included)
S_BAD = 1  # decisions with a state or an action outside the case's (not counted; the engine raises)
S_MOTION = 2  # a behaviour's part returned a motion that is not finite: the part's code (the engine raises)
S_FREE = 3  # first of a controller's own counters

G_X0 = 0
G_Y0 = 1
G_INVH = 2
G_NX = 3
G_NY = 4
G_RCHECK2 = 5
NG = 6

_JIT = {"cache": True, "error_model": "numpy"}


class World(NamedTuple):
    """What one run's controllers may read of the world besides the robots: walls (with their grid), the
    spawn box, and the items (food: points in the arena that respawn when taken; none unless the
    controller declares them). ``pend``/``grabs`` hold this step's respawn places until the step ends."""

    walls: np.ndarray
    n_walls: int
    gm: np.ndarray
    cptr: np.ndarray
    cidx: np.ndarray
    sbox: np.ndarray
    reach: float
    items: np.ndarray
    taken: np.ndarray
    n_items: int
    fg: np.ndarray
    fhead: np.ndarray
    fnext: np.ndarray
    fcell: np.ndarray
    pend: np.ndarray
    grabs: np.ndarray


class Arrays(NamedTuple):
    """Every array of a batch, runs first (the engines share it: the numba engine advances all runs, the
    pymunk engine one run's commands; :class:`swarmkit.sim.engine.Batch` documents the shapes). The same
    fields with the run axis taken are :class:`RunArrays`, a run's view inside the kernels."""

    F: np.ndarray
    I: np.ndarray
    RS: np.ndarray
    stats: np.ndarray
    counts: np.ndarray
    rng: np.ndarray
    policy: np.ndarray
    walls: np.ndarray
    n_walls: np.ndarray
    gm: np.ndarray
    cptr: np.ndarray
    cidx: np.ndarray
    sbox: np.ndarray
    reach: np.ndarray
    items: np.ndarray
    taken: np.ndarray
    lx: np.ndarray
    ly: np.ndarray
    lh: np.ndarray
    ls: np.ndarray
    lf: np.ndarray
    rcounts: np.ndarray
    hist: np.ndarray
    n_items: int


class RunArrays(NamedTuple):
    """One run's view of :class:`Arrays` (``n_walls`` and ``reach`` are scalars here)."""

    F: np.ndarray
    I: np.ndarray
    RS: np.ndarray
    stats: np.ndarray
    counts: np.ndarray
    rng: np.ndarray
    policy: np.ndarray
    walls: np.ndarray
    n_walls: int
    gm: np.ndarray
    cptr: np.ndarray
    cidx: np.ndarray
    sbox: np.ndarray
    reach: float
    items: np.ndarray
    taken: np.ndarray
    lx: np.ndarray
    ly: np.ndarray
    lh: np.ndarray
    ls: np.ndarray
    lf: np.ndarray
    rcounts: np.ndarray
    hist: np.ndarray
    n_items: int


# --- small helpers --------------------------------------------------------------------------------------


@nb.njit(inline="always", **_JIT)
def wrap_pi(a: float) -> float:
    """Angle wrapped to (-pi, pi] (the logging convention)."""
    w = a - TWO_PI * math.ceil((a - math.pi) / TWO_PI)
    if w <= -math.pi:
        w += TWO_PI
    elif w > math.pi:
        w -= TWO_PI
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


@nb.njit(**_JIT)
def timer_advance(t: int, period: int) -> int:
    """The original's counter: T cycles 1..Tlim+1 with Tlim = period - 1, so T == 1 every ``period`` steps."""
    return 1 if t > period - 1 else t + 1


@nb.njit(inline="always", **_JIT)
def transition(i, s, a, I, counts, stats, rcounts):
    """A decision in state ``s``: count the transition from the robot's previous decision's state under
    ``a`` (an action, or ``n_actions`` for the environment; a robot's first decision is not counted), also
    per robot into ``rcounts[i]`` (None or 0 robots: off), and make ``s`` the robot's state.

    A state outside ``0..n_states-1`` or an action outside ``0..n_actions`` (a controller's bug) is
    counted in ``stats[S_BAD]`` instead and leaves the robot without a state, so no array is written out of
    bounds; the engine turns the count into an error naming the controller after the step call."""
    stats[S_NDEC] += 1
    if s < 0 or s >= counts.shape[1] or a < 0 or a >= counts.shape[0]:
        stats[S_BAD] += 1
        I[I_ST, i] = -1
        return
    s_old = I[I_ST, i]
    I[I_ST, i] = s
    if s_old >= 0:
        counts[a, s_old, s] += 1
        if rcounts is not None and i < rcounts.shape[0]:
            rcounts[i, a, s_old, s] += 1


@nb.njit(inline="always", **_JIT)
def no_pair(i, j, dx, dy, cs, sn, sensed, F, I, params):
    """The sensing hook of a controller that senses nothing per pair beyond counts and the lattice."""
    return None


@nb.njit(inline="always", **_JIT)
def no_step_hook(RS, acc, params):
    """The per-step hook of a controller without run-level state."""
    return None


# --- profiling (the loop's profiling copy only: compose.kernel(..., profile=True)) -------------------

#: Slots of a run's profile vector (:func:`swarmkit.sim.loop.profile_batch`): time-stamp-counter cycles
#: spent in each phase of the step loop, then what the benchmark divides by. A phase's cycles are first
#: summed per step (or per log sample) in a scratch copy of the slots (``N_PROFILE + slot``) and only kept
#: when that step took less than :data:`PROFILE_MAX_CYCLES` in all: the counter runs while the process is
#: descheduled, and on a shared machine a step the scheduler interrupted would put milliseconds into one
#: phase. Which steps are interrupted does not depend on what they do, so the kept ones are a fair sample.
P_HEAD = 0  # oriented agents: the headings' cos and sin
P_SORT = 1  # sensing: the x-sort of the robots (sorted sweep only)
P_SWEEP = 2  # sensing without the pair hook (a copy the profile runs first: counts and lattice only)
P_SENSE = 3  # sensing as the engine runs it (with the pair hook)
P_CELL = 4  # each robot's wall-grid cell
P_CONTROL = 5  # begin_step and the controller: decisions, wall probes, motion references
P_MOTION = 6  # commands, kinematics and the look-ahead wall kill
P_END = 7  # end_step and the items taken during the step
P_LOG = 8  # the robot log and the state histogram (log instants)
P_FIT = 9  # F_g at the log instants
P_STEPS = 10  # steps kept
P_ROBOT_STEPS = 11  # robot-steps kept
P_SAMPLES = 12  # log samples kept
P_DROPPED = 13  # robot-steps and log samples not kept (interrupted)
P_ALL_ROBOT_STEPS = 14  # robot-steps profiled, kept or not
P_NEIGHBOURS = 15  # neighbours in range, summed over those
N_PROFILE = 16
PROFILE_MAX_CYCLES = 200_000  # ~0.1 ms at 2 GHz: a step of 20 aggregated robots takes a few microseconds


@intrinsic
def cycles(typingctx):
    """The CPU's time-stamp counter (``llvm.readcyclecounter``: RDTSC on x86-64), for the profile."""

    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(ir.IntType(64), [])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "llvm.readcyclecounter")
        return builder.call(fn, [])

    return types.int64(), codegen


@nb.njit(inline="always", **_JIT)
def lap(prof, slot, t):
    """Add the cycles since ``t`` to phase ``slot``'s scratch sum; the counter now."""
    now = cycles()
    prof[N_PROFILE + slot] += now - t
    return now


@nb.njit(inline="always", **_JIT)
def lap_keep(prof, first, last, count_slot, count):
    """End of a step (or a log sample): keep the scratch sums of slots ``first..last`` and add ``count`` to
    ``prof[count_slot]`` when they total less than :data:`PROFILE_MAX_CYCLES`, else count ``count`` as
    dropped; clear the scratch. Whether they were kept."""
    total = 0.0
    for k in range(first, last + 1):
        total += prof[N_PROFILE + k]
    keep = total < PROFILE_MAX_CYCLES
    for k in range(first, last + 1):
        if keep:
            prof[k] += prof[N_PROFILE + k]
        prof[N_PROFILE + k] = 0.0
    if keep:
        prof[count_slot] += count
    else:
        prof[P_DROPPED] += count
    return keep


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


@nb.njit(inline="always", **_JIT)
def probe_hits(x, y, qx, qy, walls, n_walls, cidx, a0, a1):
    """Whether a probe p-q no longer than the cell lists' reach hits a wall: p's cell list
    ``cidx[a0:a1]`` is exact for it (``a0`` < 0: p is outside the grid, test every wall)."""
    if a0 < 0:
        return hits_wall(x, y, qx, qy, walls, n_walls)
    for kw in range(a0, a1):
        k = cidx[kw]
        if segments_intersect(x, y, qx, qy, walls[k, 0], walls[k, 1], walls[k, 2], walls[k, 3]):
            return True
    return False


@nb.njit(inline="always", **_JIT)
def turn_probes_hit(x, y, c, s, walls, n_walls, cidx, a0, a1):
    """wall_avoidance_turn's test: whether either 2.5 m probe at heading +- 45 deg hits a wall."""
    if not (a0 < 0 or a1 > a0):
        return False
    rturn = TURN_PROBE * SQRT_HALF
    lx1 = x + rturn * (c - s)
    ly1 = y + rturn * (s + c)
    lx2 = x + rturn * (c + s)
    ly2 = y + rturn * (s - c)
    if a0 < 0:
        return hits_wall(x, y, lx1, ly1, walls, n_walls) or hits_wall(x, y, lx2, ly2, walls, n_walls)
    for kw in range(a0, a1):
        k = cidx[kw]
        wx0 = walls[k, 0]
        wy0 = walls[k, 1]
        wx1 = walls[k, 2]
        wy1 = walls[k, 3]
        if segments_intersect(x, y, lx1, ly1, wx0, wy0, wx1, wy1) or segments_intersect(
            x, y, lx2, ly2, wx0, wy0, wx1, wy1
        ):
            return True
    return False


@nb.njit(**_JIT)
def respawn_item(rng, sbox, walls, n_walls, reach):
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
#: rad: heading steps below this rotate (cos, sin) by a Taylor series instead of cos/sin. Why 0.1: B's
#: hardest turns (+-1 rad/s) step 0.05 rad, so at 0.05 a robot turning so paid for an exact cos and sin at
#: every step where the lattice term's yaw did not oppose its turn; 0.1 covers a lattice yaw of up to
#: 1 rad/s more, and the series' truncation (2.8e-17) stays below an eighth of an ulp of 1. Worth a few per
#: cent of B's step (docs/performance.md, "The lanes engine", stage 2).
TRIG_SMALL = 0.1


@nb.njit(inline="always", **_JIT)
def rotate(c, s, d):
    """(cos, sin) of psi + d from those of psi, for |d| < TRIG_SMALL: Taylor series of cos d and sin d to
    d^8 and d^9 (truncation below 3e-17 at |d| = 0.1: d^10 / 10!), then a rotation. Why: cos and sin of
    every heading every step measured about a quarter of B's step cost; this is a few multiplications. It is
    not bit-identical to cos(psi + d): the engine uses it only when asked (``trig_resync`` > 1) and
    recomputes exactly every ``trig_resync`` steps, so the drift stays at rounding level (~1e-15)."""
    d2 = d * d
    cd = 1.0 - d2 * (0.5 - d2 * (1.0 / 24.0 - d2 * (1.0 / 720.0 - d2 * (1.0 / 40320.0))))
    sd = d * (1.0 - d2 * (1.0 / 6.0 - d2 * (1.0 / 120.0 - d2 * (1.0 / 5040.0 - d2 * (1.0 / 362880.0)))))
    return c * cd - s * sd, s * cd + c * sd


# --- items (C's food) -------------------------------------------------------------------------------
ITEM_GRID_MAX = 64  # cells per side at most (the cell grows beyond the pick-up radius in huge boxes)


@nb.njit(inline="always", **_JIT)
def item_cell(px, py, fg):
    """(ix, iy) of point p in the food grid ``fg`` = (x0, y0, 1/h, nx, ny), unclipped."""
    return int(math.floor((px - fg[0]) * fg[2])), int(math.floor((py - fg[1]) * fg[2]))


@nb.njit(inline="always", **_JIT)
def item_insert(f, px, py, fg, head, nxt, fcell):
    """Put food item ``f`` at p into its grid cell's list (clipped to the grid: items never lie outside)."""
    ix, iy = item_cell(px, py, fg)
    nx = int(fg[3])
    ix = min(max(ix, 0), nx - 1)
    iy = min(max(iy, 0), int(fg[4]) - 1)
    c = iy * nx + ix
    fcell[f] = c
    nxt[f] = head[c]
    head[c] = f


@nb.njit(inline="always", **_JIT)
def item_grid_build(fx, fy, n_food, sbox, rf, fg, head, nxt, fcell):
    """A uniform grid over the food items and the spawn box (where respawned items land), cells a little
    larger than the pick-up radius ``rf``: an item within ``rf`` of a robot lies in the robot's cell or one
    of its 8 neighbours, so :func:`item_first` looks at those only (an exact restriction).

    Why: C's explorers test every item every step (100 items), which measured about half of C's step cost.
    ``head`` has ITEM_GRID_MAX**2 entries; ``nxt``/``fcell`` one per item.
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
    h = max(rf * (1.0 + 1e-9), (x1 - x0) / (ITEM_GRID_MAX - 1), (y1 - y0) / (ITEM_GRID_MAX - 1), 1e-9)
    fg[0] = x0
    fg[1] = y0
    fg[2] = 1.0 / h
    fg[3] = min(int((x1 - x0) / h) + 1, ITEM_GRID_MAX)
    fg[4] = min(int((y1 - y0) / h) + 1, ITEM_GRID_MAX)
    for c in range(int(fg[3]) * int(fg[4])):
        head[c] = -1
    for f in range(n_food - 1, -1, -1):
        item_insert(f, fx[f], fy[f], fg, head, nxt, fcell)


@nb.njit(inline="always", **_JIT)
def item_move(f, px, py, fg, head, nxt, fcell):
    """Move item ``f`` to p: unlink it from its cell's list, insert it in the new cell's."""
    c = fcell[f]
    if head[c] == f:
        head[c] = nxt[f]
    else:
        g = head[c]
        while nxt[g] != f:
            g = nxt[g]
        nxt[g] = nxt[f]
    item_insert(f, px, py, fg, head, nxt, fcell)


@nb.njit(inline="always", **_JIT)
def item_first(x, y, items, rf2, taken, stepno, fg, head, nxt):
    """The lowest-indexed item within the pick-up range (d^2 < rf2) not taken this step, or -1: the same
    item as a scan of the whole list in index order, testing the 3 x 3 cells around the robot only."""
    ix, iy = item_cell(x, y, fg)
    nx = int(fg[3])
    best = -1
    for cy in range(max(iy - 1, 0), min(iy + 1, int(fg[4]) - 1) + 1):
        for cx in range(max(ix - 1, 0), min(ix + 1, nx - 1) + 1):
            f = head[cy * nx + cx]
            while f >= 0:
                if best < 0 or f < best:
                    fdx = items[0, f] - x
                    fdy = items[1, f] - y
                    if fdx * fdx + fdy * fdy < rf2 and taken[f] != stepno:
                        best = f
                f = nxt[f]
    return best


@nb.njit(inline="always", **_JIT)
def take_item(w, f, stepno, rng):
    """Take item ``f`` this step: invisible to later robots of the step, respawned (uniform in the spawn box
    and in free space, drawn now from the run's generator) when the step ends."""
    w.taken[f] = stepno
    px, py = respawn_item(rng, w.sbox, w.walls, w.n_walls, w.reach)
    w.pend[0, f] = px
    w.pend[1, f] = py
    w.grabs[0] += 1


# --- fitness building blocks ---------------------------------------------------------------------------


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
