"""The grid swarm of gridswarm.py as a swarmkit case study: a **data-only** case.

It declares only what swarmkit's framework reads: the local states and their labels, the action, the kind
of policy and Model 1's size. It has no controller or fitness (``None``): swarmkit cannot simulate
it, its datasets come from ``swarmkit import`` (docs/formats.md, "Importing your own runs"), and the
commands that need a simulator refuse it with one message. Found by ``swarmkit --case-module
examples/byod/byod_case.py ...`` (or ``SWARMKIT_CASE_MODULES``, or the workflow's ``case_modules``).
"""

from swarmkit.cases.base import CaseStudy

CASE = CaseStudy(
    name="BYOD",
    title="Grid aggregation in an external numpy simulator (examples/byod; data-only)",
    controller=None,
    state_labels=tuple(f"{k} neighbour{'s' if k != 1 else ''}" for k in range(5)),
    action_labels=("move",),
    policy_kind="bernoulli",
    policy_meaning="policy[s, 0] = P(move to a random neighbouring cell | s occupied neighbours); else stay",
    fitness=None,
    duration=100.0,
    model1_hidden=30,
    model1_lr=1e-3,
)
