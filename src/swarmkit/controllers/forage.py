"""Foraging (the paper's case C) and its fitness, the nest's food level: a behaviour at the lower level.

A robot at the nest decides: its local state is the change of the nest's food level since its previous
decision at the nest, binned (``bin_gain`` bins per food unit around ``bin_offset``); it then explores
(probability ``policy[s, 0]``) or rests. An explorer wanders (a constant random yaw rate per timer cycle),
picks up the first food item within ``food_radius`` and carries it home; food respawns at once elsewhere.
Explorers eat ``explore_cost`` per timer cycle, resting robots at the nest ``rest_cost`` per step. Oriented
agent; the lattice term on its speed; the turn probes at walls. docs/design.md, "Controllers".

Why the lower level (one ``step`` that decides itself): a robot decides only at the nest, on a state it
computes there, and the nest is run-level state every robot reads as it was at the start of the step.
"""

from __future__ import annotations

import math
from typing import Any

import numba as nb
import numpy as np

from swarmkit.sim.behaviour import ENVIRONMENT, Behaviour, Fitness, forward, wrap_pi
from swarmkit.sim.controller import probability, whole_number


@nb.njit(cache=True, error_model="numpy")
def forage_bin(delta: float, gain: float, offset: float, n_states: int) -> int:
    """The state: s = floor(clip(gain * delta + offset, 0, n_states - 1)) (original: 3, 15, 29)."""
    v = gain * delta + offset
    if v < 0.0:
        v = 0.0
    top = float(n_states - 1)
    if v > top:
        v = top
    return int(math.floor(v))


def on_start(me, run, params):
    """``explore`` ~ Bernoulli(explore_initial_prob) (the original left it uninitialised); speed set."""
    me.explore = 1 if me.uniform() < params.explore_initial_prob else 0
    me.nest_seen = params.nest_initial
    return forward(params.speed, 0.0)


def begin_run(run, params):
    run.nest = params.nest_initial


def begin_step(run, params):
    run.nest0 = run.nest  # what every robot reads this step
    run.dnest = 0.0


def end_step(run, params):
    run.nest = run.nest0 + run.dnest


def step(me, run, params):
    """Home and decide at the nest, explore and carry food, or rest."""
    v, w = me.held
    r = math.sqrt(me.x * me.x + me.y * me.y)
    home_w = 0.0
    if me.chose == 0 or me.explore == 0 or me.holds != 0:
        home_w = params.home_yaw_gain * wrap_pi(math.atan2(-me.y, -me.x) - me.heading)
    if me.chose == 0:
        v, w = r, home_w
        if r < params.nest_radius:  # the decision at the nest
            me.chose = 1
            s = forage_bin(run.nest0 - me.nest_seen, params.bin_gain, params.bin_offset, me.n_states)
            a = me.decide(s, 0 if me.explore != 0 else ENVIRONMENT)
            me.nest_seen = run.nest0
            me.explore = 1 if a == 0 else 0
    if me.explore != 0:
        if me.timer == 1:
            v, w = params.speed, wrap_pi(params.explore_yaw_std * me.normal())
            run.dnest -= params.explore_cost
        if me.holds != 0:
            v, w = r, home_w
            if r < params.nest_radius:
                run.dnest += 1.0
                me.holds = 0
                me.chose = 0
                me.restart_timer()
        else:
            f = me.find_item(params.food_radius)
            if f >= 0:
                me.holds = 1
                me.take_item(f)
    else:
        v, w = r, home_w
        if me.timer == 1:
            me.chose = 0
        if r < params.nest_radius:
            run.dnest -= params.rest_cost
    return forward(v, w)


def food(swarm, run, params):
    """The nest's food level minus its initial value."""
    return run.nest - params.nest_initial


def _describe(
    fields: dict[str, Any], run: dict[str, float], params: dict[str, float], n: int
) -> dict[str, Any]:
    return {
        "nest": run["nest"],
        "food_delta": run["nest"] - params["nest_initial"],
        "holds_food": fields["holds"].astype(bool),
    }


FORAGE = Behaviour(
    name="forage",
    agent="oriented",
    params={
        "decision_period": None,  # steps of the explore/rest timer
        "speed": None,  # m/s explore speed
        "n_food": None,  # food items in the arena (respawned on pick-up)
        "nest_radius": None,  # m
        "food_radius": None,  # m, pick-up range
        "nest_initial": None,  # initial nest level
        "explore_cost": None,  # food eaten by an explorer per timer cycle
        "rest_cost": None,  # food eaten per step by a resting robot at the nest
        "explore_initial_prob": None,  # P(explore = true) at start
        "explore_yaw_std": None,  # rad/s, std of an explorer's constant yaw rate
        "home_yaw_gain": None,  # yaw rate = gain * bearing to the nest
        "bin_gain": None,  # bins per food unit
        "bin_offset": None,  # bin of a zero change
    },
    step=step,
    on_start=on_start,
    begin_run=begin_run,
    begin_step=begin_step,
    end_step=end_step,
    fields={"nest_seen": float, "chose": int, "explore": int, "holds": int},
    run_fields=("nest", "nest0", "dnest"),
    walls="turn",
    lattice="forward",
    interrupt="never",
    items="n_food",
    item_radius="food_radius",
    checks=(
        whole_number("decision_period", 1),
        whole_number("n_food", 0),
        probability("explore_initial_prob"),
    ),
    describe=_describe,
    reference_policies={
        "all-0.5": lambda case: np.full(case.policy_shape, 0.5),
        "always": lambda case: np.ones(case.policy_shape),
        # explore only when the nest has grown since the last visit (states above the no-change bin)
        "when-nest-grew": lambda case: 1.0 * (np.arange(case.n_states) > case.params["bin_offset"])[:, None],
    },
)

FOOD = Fitness(name="food", label="food gathered (nest level change)", function=food)
