"""Dispersion with half-plane sensors: a swarm task that is not in the paper, as a swarmkit case plugin.

The task: robots should spread out so that none has a neighbour within sensing range (1.8 m). The global
fitness F_g is the fraction of isolated robots. Each robot senses only *where* its neighbours are, in its
front half-plane and/or its back half-plane (its own sensing, the ``pair`` hook), so there are four local
states: none, front, back, front+back. It has two actions: drive forward at ``speed``, or turn on the spot at
``turn_rate``. It decides when its state changes or its decision timer fires, drawing an action from its
policy row (a categorical policy over the two actions). At walls it stops and turns (swarmkit's turn probes).

All three parts a case owns are here: sensing (``pair``), decision and motion (``control``), fitness
(``isolated``), each a numba function of the signature swarmkit.sim.controller.SIGNATURES gives; the
engines compose them into their compiled step loop, so this case runs at the compiled engine's speed.
docs/own-task.md (level 3) walks through this file.
"""

from __future__ import annotations

import numba as nb

from swarmkit.cases.base import CaseStudy
from swarmkit.sim import kernels as K
from swarmkit.sim._rng import categorical_row, randint_inclusive
from swarmkit.sim.controller import Controller, Fitness, whole_number

_JIT = {"cache": True, "error_model": "numpy"}

# The packed parameter vector, in this order (None: the case gives the value).
PARAMS = {"decision_period": None, "speed": None, "turn_rate": None}
P_PERIOD, P_SPEED, P_TURN = range(len(PARAMS))

# The controller's own rows of the run layout: after the engine's (F_FREE, I_FREE).
F_V = K.F_FREE  # forward speed reference [m/s]
F_W = K.F_FREE + 1  # yaw-rate reference [rad/s]
I_TIMER = K.I_FREE
I_ACTION = K.I_FREE + 1

FRONT = 1
BACK = 2


@nb.njit(inline="always", **_JIT)
def pair(i, j, dx, dy, cs, sn, sensed):
    """Sensing: each robot of a pair in range marks the half-plane (front/back of its heading) the other
    is in. (dx, dy) points from robot i to robot j."""
    sensed[i] |= FRONT if cs[i] * dx + sn[i] * dy > 0.0 else BACK
    sensed[j] |= FRONT if -(cs[j] * dx + sn[j] * dy) > 0.0 else BACK


@nb.njit(**_JIT)
def init(n, params, F, I, RS, rng):
    """Random timer phases, so that robots do not all decide on the same step."""
    period = int(params[P_PERIOD])
    for i in range(n):
        I[I_TIMER, i] = randint_inclusive(rng, period - 1)


@nb.njit(**_JIT)
def control(
    n, stepno, X, Y, cs, sn, n_nb, lgx, lgy, sensed, cell, F, I, RS, acc, params, policy, counts, stats, rng,
    rcounts, world, ref,
):  # fmt: skip
    """Every robot's step, in index order: decide on a state change or timer event (count the transition
    under the action in force, draw the next from the policy row), then drive or turn; stop and turn at
    walls."""
    period = int(params[P_PERIOD])
    for i in range(n):
        st = sensed[i]  # 0 none, 1 front, 2 back, 3 both
        t = I[I_TIMER, i]
        if st != I[K.I_ST, i] or t == 1:
            K.transition(i, st, I[I_ACTION, i], I, counts, stats, rcounts)
            a = categorical_row(rng, policy, i, st)
            I[I_ACTION, i] = a
            F[F_V, i] = params[P_SPEED] if a == 0 else 0.0
            F[F_W, i] = 0.0 if a == 0 else params[P_TURN]
        I[I_TIMER, i] = K.timer_advance(t, period)
        I[K.I_MOVING, i] = 1
        v = F[F_V, i]
        w = F[F_W, i]
        walls, n_walls, cidx = world.walls, world.n_walls, world.cidx
        if K.turn_probes_hit(X[i], Y[i], cs[i], sn[i], walls, n_walls, cidx, cell[0, i], cell[1, i]):
            v = 0.0
            w = K.TURN_RATE
        ref[0, i] = v
        ref[1, i] = w


@nb.njit(**_JIT)
def isolated(n, F, I, RS, params, parent, order):
    """F_g: the fraction of robots with no neighbour closer than the sensing range."""
    r2 = K.SENSE_RANGE * K.SENSE_RANGE
    alone = 0
    for i in range(n):
        lonely = True
        for j in range(n):
            if j != i:
                dx = F[K.F_X, j] - F[K.F_X, i]
                dy = F[K.F_Y, j] - F[K.F_Y, i]
                if dx * dx + dy * dy < r2:
                    lonely = False
                    break
        alone += lonely
    return alone / n


HALFPLANE = Controller(
    name="halfplane",
    agent="oriented",
    params=PARAMS,
    init=init,
    control=control,
    pair=pair,
    float_fields=2,
    int_fields=2,
    checks=(whole_number("decision_period", 1),),
)

ISOLATED = Fitness(name="isolated", label="fraction of isolated robots", function=isolated)

CASE = CaseStudy(
    name="Disp",
    title="Dispersion, half-plane neighbour sensors (not in the paper)",
    controller=HALFPLANE,
    state_labels=("none", "front", "back", "front+back"),
    action_labels=("forward", "turn"),
    policy_kind="categorical",
    policy_meaning="policy[s, a] = P(drive forward (a = 0) or turn on the spot (a = 1) | sensed half-planes)",
    fitness=ISOLATED,
    params={"decision_period": 41, "speed": 0.5, "turn_rate": 0.8},
    duration=100.0,
    train_max_robots=20,
    benchmark_robots=20,
    model1_hidden=20,
    model1_lr=1e-3,
    evolution_generations=20,
)
