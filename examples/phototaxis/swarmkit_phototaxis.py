"""Phototaxis: robots gather in the light, sensing the light and not one another. A swarmkit case plugin.

A lamp hangs over the arena's centre (0, 0). Each robot reads the light where it stands, in three bands
(``bright`` within ``bright_radius`` of the lamp, ``dim`` within ``dim_radius``, else ``dark``), and whether
the lamp is ``ahead`` (within 45 degrees of its heading) or ``aside`` (a directional light sensor): six local
states, every one read from the environment and none from the neighbours. Two actions: drive
forward at ``speed`` or turn on the spot at ``turn_rate``. F_g is the fraction of the swarm in the bright
disc.
"""

from swarmkit.cases.base import CaseStudy
from swarmkit.sim.behaviour import Behaviour, Fitness, forward
from swarmkit.sim.controller import whole_number

#: The light sensor's cone: the lamp is "ahead" within 45 degrees of the heading.
COS_CONE = 0.7071


def local_state(me, run, params):
    """2 * band + side: band 0 bright, 1 dim, 2 dark; side 0 the lamp ahead, 1 aside (or behind)."""
    r2 = me.x * me.x + me.y * me.y
    band = 0 if r2 < params.bright_radius**2 else (1 if r2 < params.dim_radius**2 else 2)
    # the lamp's direction (-x, -y) against the heading: ahead when within the cone
    aside = me.cos * -me.x + me.sin * -me.y <= COS_CONE * r2**0.5
    return 2 * band + aside


def act(me, action, run, params):
    """Action 0 drives forward, action 1 turns on the spot."""
    if action == 0:
        return forward(params.speed, 0.0)
    return forward(0.0, params.turn_rate)


def in_the_light(swarm, run, params):
    """F_g: the fraction of robots in the bright disc."""
    lit = 0
    for i in range(swarm.n):
        lit += swarm.x[i] ** 2 + swarm.y[i] ** 2 < params.bright_radius**2
    return lit / swarm.n


LIGHT = Behaviour(
    name="light",
    agent="oriented",
    params={
        "decision_period": None,
        "speed": None,
        "turn_rate": None,
        "bright_radius": None,
        "dim_radius": None,
    },
    local_state=local_state,
    act=act,
    walls="turn",
    interrupt="one_step",
    checks=(whole_number("decision_period", 1),),
)

IN_THE_LIGHT = Fitness(name="in_the_light", label="fraction of robots in the light", function=in_the_light)

CASE = CaseStudy(
    name="Photo",
    title="Phototaxis: gather under a lamp, sensing the light's band and side (not in the paper)",
    controller=LIGHT,
    state_labels=tuple(f"{band}/{side}" for band in ("bright", "dim", "dark") for side in ("ahead", "aside")),
    action_labels=("forward", "turn"),
    policy_kind="categorical",
    policy_meaning=(
        "policy[s, a] = P(drive forward (a = 0) or turn on the spot (a = 1) | light band and side)"
    ),
    fitness=IN_THE_LIGHT,
    params={"decision_period": 41, "speed": 0.5, "turn_rate": 0.8, "bright_radius": 4.0, "dim_radius": 10.0},
    duration=100.0, train_max_robots=20, benchmark_robots=20, evolution_generations=20,
    model1_hidden=20, model1_lr=1e-3,
)  # fmt: skip
