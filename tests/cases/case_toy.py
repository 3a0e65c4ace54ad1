"""Two data-only cases for the tests of ``swarmkit import`` (tests/test_import.py): no controller or
fitness, only what the framework reads (states, actions, labels, policy kind, Model 1's size). Loaded by
path: ``swarmkit --case-module tests/cases/case_toy.py ...``."""

from swarmkit.cases.base import CaseStudy

TOY = CaseStudy(
    name="Toy",
    title="a data-only test case: three states, one action",
    controller=None,
    state_labels=("alone", "pair", "crowd"),
    action_labels=("go",),
    policy_kind="bernoulli",
    policy_meaning="probability of going",
    fitness=None,
    model1_hidden=8,
    model1_lr=1e-3,
)
TOY2 = CaseStudy(
    name="Toy2",
    title="a data-only test case: two states, two actions",
    controller=None,
    state_labels=("a", "b"),
    action_labels=("left", "right"),
    policy_kind="categorical",
    policy_meaning="probability of each turn",
    fitness=None,
    model1_hidden=8,
    model1_lr=1e-3,
)
CASES = (TOY, TOY2)
