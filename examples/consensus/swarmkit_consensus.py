"""Consensus: the paper's own example of Model 1 (Coppola et al. 2020, § 3.1), as a swarmkit case plugin.

The task: robots that wander through the arena each hold one of three opinions and should come to agree.
The global fitness F_g is the largest fraction of the swarm that holds the same opinion. A robot only knows
whether it agrees with its direct neighbours or not: two local states, ``agree`` (no neighbour in range holds
another opinion; a robot alone agrees) and ``disagree``, as in § 3.1. Its one action (a bernoulli policy) is
*switch*: take another opinion, one of those it senses around it if there are any, else any other. Not
acting keeps its opinion, so a change of its local state is then the environment's (its neighbours moved
or changed their minds). Whatever it decides, the robot walks on in a new random direction at ``speed``.
"""

import math

from swarmkit.cases.base import CaseStudy
from swarmkit.sim.behaviour import Behaviour, Fitness, velocity
from swarmkit.sim.controller import whole_number

OPINIONS = 3


def on_start(me, run, params):
    """Each robot starts with an opinion drawn uniformly."""
    me.opinion = me.randint(OPINIONS)


def pair(me, other, dx, dy, params):
    """The neighbour's opinion as one bit: me.sensed is the set of opinions held around me."""
    return 1 << other.opinion


def local_state(me, run, params):
    """0 agree (every neighbour in range holds my opinion), 1 disagree."""
    return 0 if (me.sensed & ~(1 << me.opinion)) == 0 else 1


def act(me, action, run, params):
    """Action 0 switches to another opinion: one of those sensed around me if any, else any other; then
    walk on in a new random direction."""
    if action == 0:
        others = me.sensed & ~(1 << me.opinion)
        if others == 0:  # nobody around me disagrees: change my mind to any other opinion
            others = ((1 << OPINIONS) - 1) & ~(1 << me.opinion)
        n_others = 0
        for o in range(OPINIONS):
            n_others += (others >> o) & 1
        k = me.randint(n_others)
        for o in range(OPINIONS):
            if others & (1 << o):
                if k == 0:
                    me.opinion = o
                    break
                k -= 1
    theta = 2.0 * math.pi * me.uniform()
    return velocity(params.speed * math.cos(theta), params.speed * math.sin(theta))


def largest_agreement(swarm, run, params):
    """F_g: the largest fraction of the swarm holding one opinion."""
    best = 0
    for o in range(OPINIONS):
        held = 0
        for i in range(swarm.n):
            held += swarm.opinion[i] == o
        best = max(best, held)
    return best / swarm.n


VOTER = Behaviour(
    name="voter",
    agent="particle",
    params={"decision_period": None, "speed": None},
    fields={"opinion": int},
    on_start=on_start,
    local_state=local_state,
    act=act,
    pair=pair,
    walls="bounce",
    interrupt="never",  # a wall stops the walk, never the opinion: the action is the robot's own
    checks=(whole_number("decision_period", 1),),
)

AGREEMENT = Fitness(name="largest_agreement", label="largest agreeing fraction", function=largest_agreement)

CASE = CaseStudy(
    name="Cons",
    title="Consensus on one of three opinions, agree/disagree sensing (the paper's § 3.1 example)",
    controller=VOTER,
    state_labels=("agree", "disagree"),
    action_labels=("switch",),
    policy_kind="bernoulli",
    policy_meaning=(
        "policy[s, 0] = P(switch to another opinion, one sensed around me if any | agree or disagree)"
    ),
    fitness=AGREEMENT,
    params={"decision_period": 41, "speed": 1.0},
    duration=200.0, train_max_robots=20, benchmark_robots=20, evolution_generations=20,
    model1_hidden=20, model1_lr=1e-3,
)  # fmt: skip
