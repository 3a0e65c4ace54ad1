"""Foraging (the paper's case C) and its fitness, the nest's food level.

A robot at the nest decides: its local state is the change of the nest's food level since its previous
decision at the nest, binned (``bin_gain`` bins per food unit around ``bin_offset``); it then explores
(probability ``policy[s, 0]``) or rests. An explorer wanders (a constant random yaw rate per timer cycle),
picks up the first food item within ``food_radius`` and carries it home; food respawns at once elsewhere.
Explorers eat ``explore_cost`` per timer cycle, resting robots at the nest ``rest_cost`` per step. Oriented
agent with the turn probes at walls. docs/design.md, "Controllers".
"""

from __future__ import annotations

import math
from typing import Any

import numba as nb
import numpy as np

from swarmkit.sim import kernels as K
from swarmkit.sim._rng import normal, randint_inclusive, uniform
from swarmkit.sim.controller import Controller, Fitness, probability, whole_number
from swarmkit.sim.geometry import hits_wall, segments_intersect

_JIT = {"cache": True, "error_model": "numpy"}

PARAMS = {
    "decision_period": None,  # steps of the explore/rest timer
    "speed": None,  # m/s explore speed
    "n_food": None,  # food items in the arena (respawned on pick-up)
    "nest_radius": None,  # m
    "food_radius": None,  # m, pick-up range
    "nest_initial": None,  # initial nest level
    "explore_cost": None,  # food eaten by an explorer per timer cycle
    "rest_cost": None,  # food eaten per step by a resting robot at the nest
    "explore_initial_prob": None,  # P(explore = true) at start
    "explore_yaw_std": None,  # rad/s, std of an explorer's constant yaw rate
    "home_yaw_gain": None,  # yaw rate = gain * bearing to the nest
    "bin_gain": None,  # bins per food unit
    "bin_offset": None,  # bin of a zero change
}
(
    P_PERIOD, P_SPEED, P_N_FOOD, P_NEST_RADIUS, P_FOOD_RADIUS, P_NEST_INITIAL, P_EXPLORE_COST, P_REST_COST,
    P_EXPLORE_P0, P_YAW_STD, P_HOME_GAIN, P_BIN_GAIN, P_BIN_OFFSET,
) = range(len(PARAMS))  # fmt: skip

F_V = K.F_FREE  # forward reference [m/s] (the distance to the nest while homing)
F_W = K.F_FREE + 1  # yaw-rate reference [rad/s]
F_SREF = K.F_FREE + 2  # nest level at the robot's last decision
I_TIMER = K.I_FREE
I_CHOOSE = K.I_FREE + 1  # 1 once it has decided at the nest this cycle
I_EXPLORE = K.I_FREE + 2
I_HOLDS = K.I_FREE + 3  # holds a food item
R_NEST = 0  # the nest's food level
A_NEST0 = 0  # acc: the nest level at the start of the step (what every robot reads)
A_DNEST = 1  # acc: the nest's change during the step (applied at its end)


@nb.njit(**_JIT)
def forage_bin(delta: float, gain: float, offset: float, n_states: int) -> int:
    """The state: s = floor(clip(gain * delta + offset, 0, n_states - 1)) (original: 3, 15, 29)."""
    v = gain * delta + offset
    if v < 0.0:
        v = 0.0
    top = float(n_states - 1)
    if v > top:
        v = top
    return int(math.floor(v))


@nb.njit(**_JIT)
def init(n, params, F, I, RS, rng):
    """Random timer phases; ``explore`` ~ Bernoulli(explore_initial_prob) per robot (the original left it
    uninitialised); the nest at its initial level."""
    period = int(params[P_PERIOD])
    for i in range(n):
        I[I_TIMER, i] = randint_inclusive(rng, period - 1)
        I[I_EXPLORE, i] = 1 if uniform(rng) < params[P_EXPLORE_P0] else 0
        F[F_SREF, i] = params[P_NEST_INITIAL]
        F[F_V, i] = params[P_SPEED]
    RS[R_NEST] = params[P_NEST_INITIAL]


@nb.njit(inline="always", **_JIT)
def begin_step(RS, acc, params):
    acc[A_NEST0] = RS[R_NEST]
    acc[A_DNEST] = 0.0


@nb.njit(inline="always", **_JIT)
def end_step(RS, acc, params):
    RS[R_NEST] = acc[A_NEST0] + acc[A_DNEST]


@nb.njit(inline="always", **_JIT)
def decide(i, nest0, F, I, params, counts, stats, rng, policy, rcounts):
    """The decision at the nest: bin the nest's change since the robot's last decision, count the transition
    (action 0 if the previous decision was explore, else the environment), remember the nest level and
    draw explore ~ Bernoulli(policy[i, s, 0])."""
    I[I_CHOOSE, i] = 1
    s = forage_bin(nest0 - F[F_SREF, i], params[P_BIN_GAIN], params[P_BIN_OFFSET], policy.shape[1])
    a = 0 if I[I_EXPLORE, i] != 0 else policy.shape[2]
    K.transition(i, s, a, I, counts, stats, rcounts)
    F[F_SREF, i] = nest0
    I[I_EXPLORE, i] = 1 if uniform(rng) < policy[i, s, 0] else 0


@nb.njit(inline="always", **_JIT)
def control(
    n, stepno, X, Y, cs, sn, n_nb, lgx, lgy, sensed, cell, F, I, RS, acc, params, policy, counts, stats, rng,
    rcounts, world, ref,
):  # fmt: skip
    """Each robot's step: home and decide at the nest, explore and carry food, rest; turn at walls."""
    nest0 = acc[A_NEST0]
    nest_r = params[P_NEST_RADIUS]
    home_gain = params[P_HOME_GAIN]
    rf2 = params[P_FOOD_RADIUS] * params[P_FOOD_RADIUS]
    period = int(params[P_PERIOD])
    walls = world.walls
    n_walls = world.n_walls
    cidx = world.cidx
    rturn = K.TURN_PROBE * K.SQRT_HALF
    items = world.items
    taken = world.taken
    fg = world.fg
    fhead = world.fhead
    fnext = world.fnext
    PSI = F[K.F_PSI]
    V = F[F_V]
    W = F[F_W]
    TIMER = I[I_TIMER]
    CHOOSE = I[I_CHOOSE]
    EXPLORE = I[I_EXPLORE]
    HOLDS = I[I_HOLDS]
    dn = 0.0
    for i in range(n):
        x = X[i]
        y = Y[i]
        c = cs[i]
        s = sn[i]
        t = TIMER[i]
        lbx = c * lgx[i] + s * lgy[i]
        r = math.sqrt(x * x + y * y)
        home_w = 0.0
        if CHOOSE[i] == 0 or EXPLORE[i] == 0 or HOLDS[i] != 0:
            home_w = home_gain * K.wrap_pi(math.atan2(-y, -x) - PSI[i])
        if CHOOSE[i] == 0:
            V[i] = r
            W[i] = home_w
            if r < nest_r:
                decide(i, nest0, F, I, params, counts, stats, rng, policy, rcounts)
        if EXPLORE[i] != 0:
            if t == 1:
                V[i] = params[P_SPEED]
                W[i] = K.wrap_pi(params[P_YAW_STD] * normal(rng))
                dn -= params[P_EXPLORE_COST]
            if HOLDS[i] != 0:
                V[i] = r
                W[i] = home_w
                if r < nest_r:
                    dn += 1.0
                    HOLDS[i] = 0
                    CHOOSE[i] = 0
                    t = 1
            else:
                f = K.item_first(x, y, items, rf2, taken, stepno, fg, fhead, fnext)
                if f >= 0:
                    HOLDS[i] = 1
                    K.take_item(world, f, stepno, rng)
        else:
            V[i] = r
            W[i] = home_w
            if t == 1:
                CHOOSE[i] = 0
            if r < nest_r:
                dn -= params[P_REST_COST]
        TIMER[i] = K.timer_advance(t, period)
        v = lbx + V[i]
        w = W[i]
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
    acc[A_DNEST] += dn


@nb.njit(**_JIT)
def food(n, F, I, RS, params, parent, order):
    """The nest's food level minus its initial value."""
    return RS[R_NEST] - params[P_NEST_INITIAL]


def _describe(F: np.ndarray, I: np.ndarray, RS: np.ndarray, params: np.ndarray, n: int) -> dict[str, Any]:
    return {
        "nest": float(RS[R_NEST]),
        "food_delta": float(RS[R_NEST] - params[P_NEST_INITIAL]),
        "holds_food": I[I_HOLDS, :n].astype(bool),
    }


FORAGE = Controller(
    name="forage",
    agent="oriented",
    params=PARAMS,
    init=init,
    control=control,
    begin_step=begin_step,
    end_step=end_step,
    float_fields=3,
    int_fields=4,
    run_scalars=1,
    n_acc=2,
    items="n_food",
    item_radius="food_radius",
    checks=(
        whole_number("decision_period", 1),
        whole_number("n_food", 0),
        probability("explore_initial_prob"),
    ),
    describe=_describe,
)

FOOD = Fitness(name="food", label="food gathered (nest level change)", function=food)
