"""Aggregation with non-directional neighbour sensors (the paper's case A) and the n/clusters fitness.

Local state: the number of neighbours within the sensing range, clamped to the last state (the original
aborted on more; the ``clamped`` counter counts the decisions where the clamp fired). A robot decides when
its state changes or its timer fires: it moves (probability ``policy[s, 0]``) at ``speed`` in a direction
that keeps its previous heading up to ``heading_noise`` (a new uniform one if it was stopped), or stops.
Particle agent; a probe of 1.8 m along the reference velocity turns it to a random direction and stops it
at a wall (the original's wall_avoidance_bounce). docs/design.md, "Controllers".
"""

from __future__ import annotations

import math

import numba as nb

from swarmkit.sim import kernels as K
from swarmkit.sim._rng import normal, randint_inclusive, uniform
from swarmkit.sim.controller import Controller, Fitness, whole_number
from swarmkit.sim.geometry import hits_wall, segments_intersect

_JIT = {"cache": True, "error_model": "numpy"}

PARAMS = {
    "decision_period": None,  # steps between timer decisions
    "speed": None,  # m/s reference speed of a moving robot
    "heading_noise": None,  # rad, std of the heading change between consecutive moves
    "random_timer_phase": 1.0,  # 1: random initial timer phase (fix); 0: all phase-locked (original)
}
P_PERIOD, P_SPEED, P_HEADING_NOISE, P_RANDOM_PHASE = range(len(PARAMS))

F_REF_X = K.F_FREE  # reference velocity, global frame [m/s]
F_REF_Y = K.F_FREE + 1
I_TIMER = K.I_FREE  # T, cycling 1..Tlim+1
S_CLAMPED = K.S_FREE


@nb.njit(**_JIT)
def init(n, params, F, I, RS, rng):
    """Timer phases: uniform on 0..period-1 (``random_timer_phase``), else all 0 (the original)."""
    period = int(params[P_PERIOD])
    random_phase = params[P_RANDOM_PHASE] != 0.0
    for i in range(n):
        I[I_TIMER, i] = randint_inclusive(rng, period - 1) if random_phase else 0


@nb.njit(inline="always", **_JIT)
def decide(i, s, clamped, F, I, params, counts, stats, rng, policy, rcounts):
    """The decision in state ``s``: count the transition (action 0 if moving, else the environment), then
    move with probability ``policy[i, s, 0]`` (the robot's own policy) or stop."""
    if clamped:
        stats[S_CLAMPED] += 1
    a = 0 if I[K.I_MOVING, i] != 0 else policy.shape[2]
    K.transition(i, s, a, I, counts, stats, rcounts)
    if uniform(rng) < policy[i, s, 0]:
        if I[K.I_MOVING, i] != 0:
            theta = math.atan2(F[F_REF_Y, i], F[F_REF_X, i]) + params[P_HEADING_NOISE] * normal(rng)
        else:
            theta = K.TWO_PI * uniform(rng)
        F[F_REF_X, i] = params[P_SPEED] * math.cos(theta)
        F[F_REF_Y, i] = params[P_SPEED] * math.sin(theta)
        I[K.I_MOVING, i] = 1
    else:
        F[F_REF_X, i] = 0.0
        F[F_REF_Y, i] = 0.0
        I[K.I_MOVING, i] = 0


@nb.njit(inline="always", **_JIT)
def control(
    n, stepno, X, Y, cs, sn, n_nb, lgx, lgy, sensed, cell, F, I, RS, acc, params, policy, counts, stats, rng,
    rcounts, world, ref,
):  # fmt: skip
    """Each robot's step: decide on a state change or timer event, bounce off walls, and command the
    reference velocity plus the lattice term."""
    ns = policy.shape[1]
    period = int(params[P_PERIOD])
    walls = world.walls
    n_walls = world.n_walls
    cidx = world.cidx
    REF_X = F[F_REF_X]
    REF_Y = F[F_REF_Y]
    TIMER = I[I_TIMER]
    ST = I[K.I_ST]
    MOVING = I[K.I_MOVING]
    for i in range(n):
        x = X[i]
        y = Y[i]
        kk = n_nb[i]
        st = kk if kk < ns else ns - 1
        t = TIMER[i]
        if st != ST[i] or t == 1:
            decide(i, st, kk >= ns, F, I, params, counts, stats, rng, policy, rcounts)
        TIMER[i] = K.timer_advance(t, period)
        # wall_avoidance_bounce: probe 1.8 m along v_ref (+x when v_ref = 0: atan2(0, 0) = 0)
        vx = REF_X[i]
        vy = REF_Y[i]
        mag = math.sqrt(vx * vx + vy * vy)
        if mag > 0.0:
            ex = K.BOUNCE_PROBE * vx / mag
            ey = K.BOUNCE_PROBE * vy / mag
        else:
            ex = K.BOUNCE_PROBE
            ey = 0.0
        a0 = cell[0, i]
        hit = False
        if a0 < 0:
            hit = hits_wall(x, y, x + ex, y + ey, walls, n_walls)
        else:  # the probe (1.8 m) is shorter than the cell list's reach: the list is exact
            for kw in range(a0, cell[1, i]):
                w = cidx[kw]
                if segments_intersect(
                    x, y, x + ex, y + ey, walls[w, 0], walls[w, 1], walls[w, 2], walls[w, 3]
                ):
                    hit = True
                    break
        if hit:
            theta = K.TWO_PI * uniform(rng)
            vx = mag * math.cos(theta)
            vy = mag * math.sin(theta)
            REF_X[i] = vx
            REF_Y[i] = vy
            MOVING[i] = 0
        ref[0, i] = lgx[i] + vx
        ref[1, i] = lgy[i] + vy


@nb.njit(**_JIT)
def clusters(n, F, I, RS, params, parent, order):
    """n / (connected clusters of the graph 'distance < 1.8 m'): 1 when dispersed, n when aggregated."""
    return n / K.n_clusters(F[K.F_X], F[K.F_Y], n, parent, order)


AGGREGATION = Controller(
    name="aggregation",
    agent="particle",
    params=PARAMS,
    init=init,
    control=control,
    float_fields=2,
    int_fields=1,
    counters=("clamped",),
    checks=(whole_number("decision_period", 1),),
)

CLUSTERS = Fitness(name="clusters", label="n / clusters", function=clusters)
