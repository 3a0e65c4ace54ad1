"""Aggregation with directional (4-sector) neighbour sensors: the probabilistic finite-state machine of the
paper's cases B1 and B2.

Local state: occupancy of four +-45 deg sectors (bit 8 front, 4 left = +90 deg, 2 back, 1 right), 16 states.
A robot decides when its state changes or its timer fires, drawing one of eight yaw-rate actions from its
policy row; it drives at ``speed`` (or ``speed * |omega|``, ``speed_coupled``), optionally straight once
the timer passes ``straight_after`` steps (B2), plus the lattice term. Oriented agent; two 2.5 m probes at
+-45 deg stop and turn it at walls (wall_avoidance_turn). docs/design.md, "Controllers".
"""

from __future__ import annotations

import numba as nb
import numpy as np

from swarmkit.sim import kernels as K
from swarmkit.sim._rng import categorical_row, randint_inclusive, uniform
from swarmkit.sim.controller import Controller, probability, whole_number
from swarmkit.sim.geometry import hits_wall, segments_intersect

_JIT = {"cache": True, "error_model": "numpy"}

#: Sector names for bits 8, 4, 2, 1: front = the heading, left = +90 deg (the positive-yaw side).
SECTORS = ("front", "left", "back", "right")
YAW_RATES = (-1.0, -0.7, -0.3, -0.1, 0.1, 0.3, 0.7, 1.0)  # rad/s, action a -> omega_a
_YAW = np.array(YAW_RATES)
FRONT_NEG = 16  # sensing flag: a front detection in (-45, 0) deg only (see pfsm_state)


def state_label(s: int) -> str:
    """Label of a 4-sector occupancy state: bit 8 front, 4 left (+90 deg), 2 back, 1 right (-90 deg)."""
    names = [name for bit, name in zip((8, 4, 2, 1), SECTORS, strict=True) if s & bit]
    return "+".join(names) if names else "none"


STATE_LABELS = tuple(state_label(s) for s in range(16))
ACTION_LABELS = tuple(f"turn {w:+.1f} rad/s" for w in YAW_RATES)

PARAMS = {
    "decision_period": None,  # steps between timer decisions
    "speed": None,  # m/s forward reference
    "speed_coupled": 0.0,  # 1: forward speed = speed * |omega_a| (B2)
    "straight_after": -1.0,  # >= 0: yaw rate zeroed once the timer passes this many steps (B2); -1: never
    "front_dropout": 0.0,  # probability of missing a (-45, 0) deg front detection (original's bug: ~0.5)
}
P_PERIOD, P_SPEED, P_SPEED_COUPLED, P_STRAIGHT_AFTER, P_FRONT_DROPOUT = range(len(PARAMS))

F_V = K.F_FREE  # forward reference [m/s]
F_W = K.F_FREE + 1  # yaw-rate reference [rad/s]
I_TIMER = K.I_FREE  # T, cycling 1..Tlim+1
I_ACTION = K.I_FREE + 1  # the action in force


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
    """The state (0..15) from sensed sector bits.

    A front detection made only in (-45, 0) deg is lost with probability ``dropout``: 0 gives the symmetric
    sector of the fix; the original lost it about half the time (uninitialised memory).
    """
    s = code & 15
    if (code & FRONT_NEG) != 0 and (s & 8) == 0:
        if dropout <= 0.0 or uniform(rng) >= dropout:
            s |= 8
    return s


@nb.njit(inline="always", **_JIT)
def pair(i, j, dx, dy, cs, sn, sensed):
    """Each robot of a pair in range sees the other in one sector (body-frame offsets: no trigonometry)."""
    sensed[i] |= sector_code(cs[i] * dx + sn[i] * dy, cs[i] * dy - sn[i] * dx)
    sensed[j] |= sector_code(-(cs[j] * dx + sn[j] * dy), sn[j] * dx - cs[j] * dy)


@nb.njit(**_JIT)
def init(n, params, F, I, RS, rng):
    """Random timer phases, uniform on 0..period-1."""
    period = int(params[P_PERIOD])
    for i in range(n):
        I[I_TIMER, i] = randint_inclusive(rng, period - 1)


@nb.njit(inline="always", **_JIT)
def decide(i, s, F, I, params, counts, stats, rng, policy, rcounts):
    """The decision in state ``s``: count the transition under the action in force (the environment if not
    moving), then draw a new action from row s of the robot's own policy."""
    ac = I[I_ACTION, i] if I[K.I_MOVING, i] != 0 else policy.shape[2]
    K.transition(i, s, ac, I, counts, stats, rcounts)
    a = categorical_row(rng, policy, i, s)
    I[I_ACTION, i] = a
    w = _YAW[a]
    F[F_V, i] = params[P_SPEED] * abs(w) if params[P_SPEED_COUPLED] != 0.0 else params[P_SPEED]
    F[F_W, i] = w


@nb.njit(inline="always", **_JIT)
def control(
    n, stepno, X, Y, cs, sn, n_nb, lgx, lgy, sensed, cell, F, I, RS, acc, params, policy, counts, stats, rng,
    rcounts, world, ref,
):  # fmt: skip
    """Each robot's step: decide, keep the yaw or go straight (B2), add the lattice term, turn at walls."""
    period = int(params[P_PERIOD])
    dropout = params[P_FRONT_DROPOUT]
    straight_after = params[P_STRAIGHT_AFTER]
    walls = world.walls
    n_walls = world.n_walls
    cidx = world.cidx
    rturn = K.TURN_PROBE * K.SQRT_HALF
    V = F[F_V]
    W = F[F_W]
    TIMER = I[I_TIMER]
    ST = I[K.I_ST]
    MOVING = I[K.I_MOVING]
    for i in range(n):
        x = X[i]
        y = Y[i]
        c = cs[i]
        s = sn[i]
        lbx = c * lgx[i] + s * lgy[i]
        st = pfsm_state(sensed[i], dropout, rng)
        t = TIMER[i]
        if st != ST[i] or t == 1:
            decide(i, st, F, I, params, counts, stats, rng, policy, rcounts)
        if straight_after >= 0.0 and t > straight_after:
            W[i] = 0.0
        TIMER[i] = K.timer_advance(t, period)
        v = V[i] + lbx
        w = W[i] + (c * lgy[i] - s * lgx[i])
        MOVING[i] = 1
        # wall_avoidance_turn: probes of 2.5 m at psi + 45 deg and psi - 45 deg (written out: a helper
        # taking the wall arrays per robot measured slower)
        a0 = cell[0, i]
        a1 = cell[1, i]
        if a0 < 0 or a1 > a0:
            lx1 = x + rturn * (c - s)
            ly1 = y + rturn * (s + c)
            lx2 = x + rturn * (c + s)
            ly2 = y + rturn * (s - c)
            hit = False
            if a0 < 0:
                hit = hits_wall(x, y, lx1, ly1, walls, n_walls) or hits_wall(x, y, lx2, ly2, walls, n_walls)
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
                w = K.TURN_RATE
        ref[0, i] = v
        ref[1, i] = w


def _needs_16_by_8(case) -> list[str]:
    if case.n_states != 16 or case.n_actions != len(YAW_RATES):
        return [f"the pfsm controller needs 16 states and {len(YAW_RATES)} actions, not {case.policy_shape}"]
    return []


PFSM = Controller(
    name="pfsm",
    agent="oriented",
    params=PARAMS,
    init=init,
    control=control,
    pair=pair,
    float_fields=2,
    int_fields=2,
    checks=(whole_number("decision_period", 1), probability("front_dropout")),
    case_check=_needs_16_by_8,
)
