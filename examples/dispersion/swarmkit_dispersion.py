"""Dispersion with half-plane sensors: a swarm task that is not in the paper, as a swarmkit case plugin.

The task: robots should spread out so that none has a neighbour within sensing range (1.8 m); the global
fitness F_g is the fraction of isolated robots. Each robot senses only *where* its neighbours are: in its
front half-plane, its back half-plane, both or neither (four local states). It has two actions: drive
forward at ``speed``, or turn on the spot at ``turn_rate``; the engine draws one from the robot's policy row
when its state changes or its decision timer fires, counts the transition, and turns the robot away from
walls (``walls="turn"``). docs/own-task.md (level 3) walks through this file.
"""

from swarmkit.cases.base import CaseStudy
from swarmkit.sim.behaviour import Behaviour, Fitness, forward
from swarmkit.sim.controller import whole_number

FRONT, BACK = 1, 2


def pair(me, other, dx, dy, params):
    """The half-plane (of my heading) the neighbour at offset (dx, dy) is in."""
    return FRONT if me.cos * dx + me.sin * dy > 0.0 else BACK


def local_state(me, run, params):
    """0 none, 1 front, 2 back, 3 both: the half-planes with a neighbour in range."""
    return me.sensed


def act(me, action, run, params):
    """Action 0 drives forward, action 1 turns on the spot."""
    if action == 0:
        return forward(params.speed, 0.0)
    return forward(0.0, params.turn_rate)


def isolated(swarm, run, params):
    """F_g: the fraction of robots with no neighbour closer than the sensing range (1.8 m)."""
    alone = 0
    for i in range(swarm.n):
        near = 0  # robots closer than 1.8 m, itself included
        for j in range(swarm.n):
            near += (swarm.x[j] - swarm.x[i]) ** 2 + (swarm.y[j] - swarm.y[i]) ** 2 < 1.8**2
        alone += near == 1
    return alone / swarm.n


HALFPLANE = Behaviour(
    name="halfplane",
    agent="oriented",
    params={"decision_period": None, "speed": None, "turn_rate": None},
    local_state=local_state,
    act=act,
    pair=pair,
    walls="turn",
    interrupt="one_step",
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
    duration=100.0, train_max_robots=20, benchmark_robots=20, evolution_generations=20,
    model1_hidden=20, model1_lr=1e-3,
)  # fmt: skip
