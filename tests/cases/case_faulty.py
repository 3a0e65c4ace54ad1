"""A case whose compiled parts are wrong on purpose, for the tests of run-time faults
(tests/test_case_faults.py): with ``fault = 1`` its controller gives a local state outside its four, with
``fault = 2`` its fitness returns NaN, with ``fault = 0`` it is a correct (if dull) case. One controller for
all of them, so the tests compile one kernel. Loaded by path: ``swarmkit --case-module
tests/cases/case_faulty.py ...``.

Two rare faults, the kind a short check of a few robots misses (``swarmkit check-case --quick`` passes both;
the default check must not): ``fault = 3``, the fitness is NaN only while a robot is in the region x > 12 m,
y > 12 m (the north-east corner of the 40 m arena: outside the quick check's 20 m one); ``fault = 4``, a
state outside the four only for a robot with 4 or more neighbours. Cases FaultyRegion and FaultyCrowd (CASES)
are Faulty with these faults and the benchmark of 20 robots in square20 for 5 s."""

import dataclasses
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
    """Every 20th step each robot 'decides' its state = its neighbour count (5, outside the case's 0..3,
    with fault 1, and with fault 4 when it has 4+ neighbours); nobody moves."""
    for i in range(n):
        if stepno % 20 == 1:
            s = 5 if params[0] == 1.0 or (params[0] == 4.0 and n_nb[i] >= 4) else min(n_nb[i], 3)
            K.transition(i, s, 0, I, counts, stats, rcounts)
        ref[0, i] = 0.0
        ref[1, i] = 0.0


@nb.njit(cache=True)
def fitness(n, F, I, RS, params, parent, order):
    if params[0] == 2.0:
        return math.nan
    if params[0] == 3.0:
        for i in range(n):
            if F[K.F_X, i] > 12.0 and F[K.F_Y, i] > 12.0:
                return math.nan
    return float(n)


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

RARE = {"benchmark_robots": 20, "train_max_robots": 20, "benchmark_arena": "square20"}
CASES = (
    dataclasses.replace(
        CASE,
        name="FaultyRegion",
        title="NaN fitness in the north-east corner (tests)",
        params={"fault": 3.0},
        **RARE,
    ),
    dataclasses.replace(
        CASE,
        name="FaultyCrowd",
        title="a state out of range with 4+ neighbours (tests)",
        params={"fault": 4.0},
        **RARE,
    ),
)
