"""Case study B2: B1 with speed coupled to the turn rate, straight after 1 s (paper §"Case study B2").

Same sensors, states and actions as B1. Forward speed = 0.5 |omega_a|; the yaw rate is applied only in the
first 20 steps (1 s) of each 41-step decision cycle.
"""

from swarmkit.cases.base import CaseStudy
from swarmkit.controllers.aggregation import CLUSTERS
from swarmkit.controllers.pfsm import ACTION_LABELS, PFSM, STATE_LABELS

CASE = CaseStudy(
    name="B2",
    title="Aggregation, directional sensors, speed coupled to turn rate",
    controller=PFSM,
    state_labels=STATE_LABELS,
    action_labels=ACTION_LABELS,
    policy_kind="categorical",
    policy_meaning="policy[s, a] = P(choose yaw-rate action a | sector occupancy s)",
    fitness=CLUSTERS,
    params={
        "decision_period": 41,
        "speed": 0.5,
        "speed_coupled": 1.0,
        "straight_after": 20.0,
        "front_dropout": 0.0,
    },
    duration=200.0,
    train_max_robots=30,
    benchmark_robots=30,
    model1_hidden=30,
    model1_lr=1e-5,
    evolution_generations=300,
)
