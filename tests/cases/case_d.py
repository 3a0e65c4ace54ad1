"""A case study from outside swarmkit, for the tests of case discovery (swarmkit.cases; docs/design.md,
"How to add a case study"): case D, aggregation run faster and smaller.

It reuses case A's controller, states and fitness (as cases/a.py builds its CaseStudy) with other parameters:
decisions every second, slower robots, short runs of small swarms, a small Model 1, and its benchmarks in
the 10 m arena. Loaded by path: ``swarmkit --case-module tests/cases/case_d.py ...``.
"""

from swarmkit.cases.base import CaseStudy
from swarmkit.controllers.aggregation import AGGREGATION, CLUSTERS

CASE = CaseStudy(
    name="D",
    title="Aggregation, quick decisions (a test case from outside the package)",
    controller=AGGREGATION,
    state_labels=tuple(f"{k} neighbour{'s' if k != 1 else ''}" for k in range(7)) + ("7+ neighbours",),
    action_labels=("move",),
    policy_kind="bernoulli",
    policy_meaning="policy[s, 0] = P(move at 0.3 m/s in a random direction | s neighbours); else stop",
    fitness=CLUSTERS,
    params={
        "decision_period": 21,  # steps between timer decisions (1 s * 20 Hz + 1)
        "speed": 0.3,
        "heading_noise": 0.5,
        "random_timer_phase": 1.0,
    },
    duration=20.0,
    train_max_robots=8,
    benchmark_robots=8,
    model1_hidden=8,
    model1_lr=1e-3,
    evolution_generations=2,
    benchmark_arena="square10",
    edge_threshold=0.05,
)
