"""A behaviour whose act returns a NaN speed when its parameter ``fault`` is 1 (tests/test_behaviour.py):
one compiled kernel serves the good and the faulty case."""

from swarmkit.cases.base import CaseStudy
from swarmkit.sim.behaviour import Behaviour, Fitness, velocity


def local_state(me, run, params):
    return min(me.n_neighbours, 1)


def act(me, action, run, params):
    speed = params.speed * (float("nan") if params.fault != 0.0 else 1.0)
    return velocity(speed, 0.0)


def spread(swarm, run, params):
    return swarm.x[0] - swarm.x[swarm.n - 1]


NANNY = Behaviour(
    name="nanny",
    agent="particle",
    params={"decision_period": 21, "speed": 0.3, "fault": 0.0},
    local_state=local_state,
    act=act,
)

CASE = CaseStudy(
    name="Nanny",
    title="A behaviour with a NaN motion on demand (a test case)",
    controller=NANNY,
    state_labels=("alone", "not alone"),
    action_labels=("move",),
    policy_kind="bernoulli",
    policy_meaning="policy[s, 0] = P(move | s)",
    fitness=Fitness(name="spread", label="x spread", function=spread),
    params={"fault": 1.0},
    duration=2.0,
    train_max_robots=4,
    benchmark_robots=4,
    model1_hidden=4,
    model1_lr=1e-3,
)
