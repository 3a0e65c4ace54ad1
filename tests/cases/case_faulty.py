"""A case whose compiled parts are wrong on purpose, for the tests of run-time faults
(tests/test_case_faults.py): with ``fault = 1`` its controller gives a local state outside its four, with
``fault = 2`` its fitness returns NaN, with ``fault = 0`` it is a correct (if dull) case. One controller for
all three, so the tests compile one kernel. Loaded by path: ``swarmkit --case-module
tests/cases/case_faulty.py ...``."""

import math

import numba as nb

from swarmkit.cases.base import CaseStudy
from swarmkit.sim import kernels as K
from swarmkit.sim.controller import Controller, Fitness


@nb.njit(cache=True)
def init(n, params, F, I, RS, rng):
    return None


@nb.njit(cache=True)
def control(
    n, stepno, X, Y, cs, sn, n_nb, lgx, lgy, sensed, cell, F, I, RS, acc, params, policy, counts, stats, rng,
    rcounts, world, ref,
):  # fmt: skip
    """Every 20th step each robot 'decides' its state = its neighbour count (5 with fault 1: outside the
    case's 0..3); nobody moves."""
    for i in range(n):
        if stepno % 20 == 1:
            s = 5 if params[0] == 1.0 else min(n_nb[i], 3)
            K.transition(i, s, 0, I, counts, stats, rcounts)
        ref[0, i] = 0.0
        ref[1, i] = 0.0


@nb.njit(cache=True)
def fitness(n, F, I, RS, params, parent, order):
    return math.nan if params[0] == 2.0 else float(n)


FAULTY = Controller(name="faulty", agent="particle", params={"fault": 0.0}, init=init, control=control)
CASE = CaseStudy(
    name="Faulty",
    title="a case with a faulty controller and fitness (tests)",
    controller=FAULTY,
    state_labels=("0", "1", "2", "3+"),
    action_labels=("stay",),
    policy_kind="bernoulli",
    policy_meaning="unused",
    fitness=Fitness(name="faulty", label="n, or NaN with fault 2", function=fitness),
    params={"fault": 0.0},
    duration=5.0,
    train_max_robots=4,
    benchmark_robots=4,
    model1_hidden=4,
    model1_lr=1e-3,
)
