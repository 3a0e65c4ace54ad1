"""Aggregation with non-directional neighbour sensors (the paper's case A) and the n/clusters fitness.

Local state: the number of neighbours in range, clamped to the last state (the original aborted on more;
the ``clamped`` counter counts the decisions where the clamp fired). On a decision the robot moves
(probability ``policy[s, 0]``) at ``speed`` in a direction that keeps its previous heading up to
``heading_noise`` (a new uniform one if it was not moving), or stops. Particle agent with the lattice term;
at walls it bounces (a 1.8 m probe along its velocity turns it to a random direction and interrupts its
action: the original's wall_avoidance_bounce). docs/design.md, "Controllers".
"""

from __future__ import annotations

import math

import numpy as np

from swarmkit.sim.behaviour import Behaviour, Fitness, stand_still, velocity
from swarmkit.sim.controller import whole_number


def local_state(me, run, params):
    """Neighbours in range; the last state holds that many or more."""
    return min(me.n_neighbours, me.n_states - 1)


def act(me, action, run, params):
    """Move on (the heading kept up to noise) or off in a uniform direction; or stand still."""
    if me.n_neighbours >= me.n_states:
        run.clamped += 1
    if action != 0:
        return stand_still()
    if me.action == 0:
        theta = math.atan2(me.held_vy, me.held_vx) + params.heading_noise * me.normal()
    else:
        theta = 2.0 * math.pi * me.uniform()
    return velocity(params.speed * math.cos(theta), params.speed * math.sin(theta))


#: Policies whose behaviour is easy to state, for the sim-to-sim comparison of the engines.
REFERENCE_POLICIES = {
    "all-0.5": lambda case: np.full(case.policy_shape, 0.5),
    "always": lambda case: np.ones(case.policy_shape),
    "only-when-alone": lambda case: np.eye(case.n_states, 1),
}


def clusters(swarm, run, params):
    """n / (connected clusters of the graph 'distance < 1.8 m'): 1 when dispersed, n when aggregated."""
    return swarm.n / swarm.clusters()


AGGREGATION = Behaviour(
    name="aggregation",
    agent="particle",
    params={
        "decision_period": None,  # steps between timer decisions
        "speed": None,  # m/s reference speed of a moving robot
        "heading_noise": None,  # rad, std of the heading change between consecutive moves
        "random_timer_phase": 1.0,  # 1: random initial timer phase (fix); 0: all phase-locked (original)
    },
    local_state=local_state,
    act=act,
    counters=("clamped",),
    random_phase="random_timer_phase",
    walls="bounce",
    lattice=True,
    interrupt="until_decision",
    checks=(whole_number("decision_period", 1),),
    reference_policies=REFERENCE_POLICIES,
)

CLUSTERS = Fitness(name="clusters", label="n / clusters", function=clusters)
