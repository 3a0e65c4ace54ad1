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

from swarmkit.sim.behaviour import Behaviour, forward
from swarmkit.sim.controller import probability, whole_number

#: Sector names for bits 8, 4, 2, 1: front = the heading, left = +90 deg (the positive-yaw side).
SECTORS = ("front", "left", "back", "right")
YAW_RATES = (-1.0, -0.7, -0.3, -0.1, 0.1, 0.3, 0.7, 1.0)  # rad/s, action a -> omega_a
_YAW = np.array(YAW_RATES)
FRONT_NEG = 16  # sensing flag: a front detection in (-45, 0) deg only (see local_state)


def state_label(s: int) -> str:
    """Label of a 4-sector occupancy state: bit 8 front, 4 left (+90 deg), 2 back, 1 right (-90 deg)."""
    names = [name for bit, name in zip((8, 4, 2, 1), SECTORS, strict=True) if s & bit]
    return "+".join(names) if names else "none"


STATE_LABELS = tuple(state_label(s) for s in range(16))
ACTION_LABELS = tuple(f"turn {w:+.1f} rad/s" for w in YAW_RATES)


@nb.njit(inline="always", cache=True, error_model="numpy")
def sector_code(f: float, l: float) -> int:
    """Sector bit of a neighbour at body-frame offset (forward f, left l).

    Front (8) is |bearing| < 45 deg, i.e. f > |l|; +90 deg (4): l > |f|; back (2): -f > |l|; -90 deg (1):
    -l > |f|. Exact 45-degree boundaries belong to no sector, as in the original. A front detection in
    (-45, 0) deg gives :data:`FRONT_NEG` instead of 8, so that :func:`local_state` can apply the optional
    drop-out of the original's bug. Branch-free: in an aggregate a neighbour's sector is close to random.
    """
    af = abs(f)
    al = abs(l)
    front = int(f > al)
    return (
        front * (8 + (FRONT_NEG - 8) * (1 - int(l >= 0.0)))
        + 4 * int(l > af)
        + 2 * int(-f > al)
        + int(-l > af)
    )


def pair(me, other, dx, dy, params):
    """The sector the neighbour at (dx, dy) is in, in the robot's body frame (no trigonometry)."""
    return sector_code(me.cos * dx + me.sin * dy, me.cos * dy - me.sin * dx)


def local_state(me, run, params):
    """The occupied sectors; a front detection made only in (-45, 0) deg is lost with probability
    ``front_dropout`` (0: the symmetric sector of the fix; the original lost it about half the time)."""
    s = me.sensed & 15
    if (me.sensed & FRONT_NEG) != 0 and (s & 8) == 0:
        if params.front_dropout <= 0.0 or me.uniform() >= params.front_dropout:
            s |= 8
    return s


def act(me, action, run, params):
    """Turn at the action's yaw rate, at ``speed`` (times |omega| when ``speed_coupled``)."""
    w = _YAW[action]
    return forward(params.speed * abs(w) if params.speed_coupled != 0.0 else params.speed, w)


def move(me, run, params):
    """B2: straight on once the timer has passed ``straight_after`` steps since the decision."""
    if params.straight_after >= 0.0 and me.timer > params.straight_after:
        return forward(me.held_speed, 0.0)
    return me.held


#: Policies whose behaviour is easy to state, for the sim-to-sim comparison of the engines: uniform,
#: straight on (+-0.1 rad/s), hard turns (+-1 rad/s).
REFERENCE_POLICIES = {
    "uniform": lambda case: np.full(case.policy_shape, 1.0 / case.n_actions),
    "straight": lambda case: np.tile([0, 0, 0, 0.5, 0.5, 0, 0, 0], (case.n_states, 1)),
    "hard-turns": lambda case: np.tile([0.5, 0, 0, 0, 0, 0, 0, 0.5], (case.n_states, 1)),
}


def _needs_16_by_8(case) -> list[str]:
    if case.n_states != 16 or case.n_actions != len(YAW_RATES):
        return [f"the pfsm controller needs 16 states and {len(YAW_RATES)} actions, not {case.policy_shape}"]
    return []


PFSM = Behaviour(
    name="pfsm",
    agent="oriented",
    params={
        "decision_period": None,  # steps between timer decisions
        "speed": None,  # m/s forward reference
        "speed_coupled": 0.0,  # 1: forward speed = speed * |omega_a| (B2)
        "straight_after": -1.0,  # >= 0: yaw rate zeroed once the timer passes this many steps (B2); -1: never
        "front_dropout": 0.0,  # probability of missing a (-45, 0) deg front detection (original's bug: ~0.5)
    },
    local_state=local_state,
    act=act,
    move=move,
    pair=pair,
    walls="turn",
    lattice=True,
    interrupt="one_step",
    checks=(whole_number("decision_period", 1), probability("front_dropout")),
    case_check=_needs_16_by_8,
    reference_policies=REFERENCE_POLICIES,
)
