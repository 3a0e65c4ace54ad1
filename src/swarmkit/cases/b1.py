"""Case study B1: aggregation with directional (4-sector) neighbour sensors (paper §"Case study B1").

Local state: occupancy of four +-45 deg sectors (front, left, back, right), 16 states. Eight actions: drive at
0.5 m/s with one of eight yaw rates. The policy's rows are distributions over actions. Oriented agent.
"""

from swarmkit.cases.base import CaseStudy
from swarmkit.controllers.aggregation import CLUSTERS
from swarmkit.controllers.pfsm import ACTION_LABELS, PFSM, STATE_LABELS

CASE = CaseStudy(
    name="B1",
    title="Aggregation, directional neighbour sensors",
    controller=PFSM,
    state_labels=STATE_LABELS,
    action_labels=ACTION_LABELS,
    policy_kind="categorical",
    policy_meaning="policy[s, a] = P(choose yaw-rate action a | sector occupancy s)",
    fitness=CLUSTERS,
    params={
        "decision_period": 101,  # steps (5.05 s), as the original; the paper's text says 0.5 Hz
        "speed": 0.5,  # m/s forward reference
        "speed_coupled": 0.0,  # 1: forward speed = speed * |omega_a| (B2)
        "straight_after": -1.0,  # >= 0: yaw rate zeroed once the timer passes this many steps (B2); -1: never
        "front_dropout": 0.0,  # probability of missing a (-45, 0) deg front detection (original's bug: ~0.5)
    },
    duration=200.0,
    train_max_robots=30,
    benchmark_robots=30,
    model1_hidden=30,
    model1_lr=1e-5,
    evolution_generations=300,
)
