"""Pairs: robots should stand in twos, with a stop action besides two motions. A swarmkit case plugin.

The task: every robot should have exactly one neighbour within sensing range (1.8 m); F_g is the fraction
of the swarm that has. A robot counts its neighbours: ``alone``, ``one`` or ``crowd`` (two or more), three
local states. Three actions: drive forward at ``speed``, turn on the spot at ``turn_rate``, or stop. A stopped
robot stays put until it decides again (its state changes or its decision timer fires), so stopping next to
the right number of neighbours is what this task learns; turning is a second way of not going anywhere.
"""

from swarmkit.cases.base import CaseStudy
from swarmkit.sim.behaviour import Behaviour, Fitness, forward, stand_still
from swarmkit.sim.controller import whole_number


def local_state(me, run, params):
    """0 alone, 1 one neighbour, 2 a crowd (two or more)."""
    return min(me.n_neighbours, 2)


def act(me, action, run, params):
    """Action 0 drives forward, 1 turns on the spot, 2 stops."""
    if action == 0:
        return forward(params.speed, 0.0)
    if action == 1:
        return forward(0.0, params.turn_rate)
    return stand_still()


def paired(swarm, run, params):
    """F_g: the fraction of robots with exactly one neighbour closer than 1.8 m."""
    ones = 0
    for i in range(swarm.n):
        near = 0  # robots closer than 1.8 m, itself included
        for j in range(swarm.n):
            near += (swarm.x[j] - swarm.x[i]) ** 2 + (swarm.y[j] - swarm.y[i]) ** 2 < 1.8**2
        ones += near == 2
    return ones / swarm.n


PAIRING = Behaviour(
    name="pairing",
    agent="oriented",
    params={"decision_period": None, "speed": None, "turn_rate": None},
    local_state=local_state,
    act=act,
    walls="turn",
    interrupt="one_step",
    checks=(whole_number("decision_period", 1),),
)

PAIRED = Fitness(name="paired", label="fraction of robots with exactly one neighbour", function=paired)

CASE = CaseStudy(
    name="Pairs",
    title="Pairs: stand in twos, neighbour-count sensing, forward / turn / stop (not in the paper)",
    controller=PAIRING,
    state_labels=("alone", "one", "crowd"),
    action_labels=("forward", "turn", "stop"),
    policy_kind="categorical",
    policy_meaning="policy[s, a] = P(drive forward (a = 0), turn on the spot (1) or stop (2) | neighbours)",
    fitness=PAIRED,
    params={"decision_period": 41, "speed": 0.5, "turn_rate": 0.8},
    duration=150.0, train_max_robots=20, benchmark_robots=20, evolution_generations=20,
    model1_hidden=20, model1_lr=1e-3,
)  # fmt: skip
