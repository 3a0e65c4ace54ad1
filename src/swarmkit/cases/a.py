"""Case study A: aggregation with non-directional neighbour sensors (paper §"Case study A").

Local state: the number of neighbours within 1.8 m, clamped to 7 (the original aborted on 8+). Single action
"move": ``policy[s, 0]`` = P(move | s neighbours); otherwise the robot stops. Particle agent.
"""

from swarmkit.cases.base import CaseStudy
from swarmkit.controllers.aggregation import AGGREGATION, CLUSTERS

CASE = CaseStudy(
    name="A",
    title="Aggregation, non-directional neighbour sensors",
    controller=AGGREGATION,
    state_labels=tuple(f"{k} neighbour{'s' if k != 1 else ''}" for k in range(7)) + ("7+ neighbours",),
    action_labels=("move",),
    policy_kind="bernoulli",
    policy_meaning="policy[s, 0] = P(move at 0.5 m/s in a random direction | s neighbours); else stop",
    fitness=CLUSTERS,
    params={
        "decision_period": 41,  # steps between timer decisions (Tlim + 1 = 2 s * 20 Hz + 1)
        "speed": 0.5,  # m/s reference speed of a moving robot
        "heading_noise": 0.5,  # rad, std of the heading change between consecutive moves
        "random_timer_phase": 1.0,  # 1: random initial timer phase (fix); 0: all phase-locked (original)
    },
    duration=200.0,
    train_max_robots=30,
    benchmark_robots=30,
    model1_hidden=30,
    model1_lr=1e-5,
)
