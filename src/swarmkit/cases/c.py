"""Case study C: foraging (paper §"Case study C").

Local state: the change of the nest's food level since the robot's previous decision at the nest, in 30 bins
of 1/3 food unit, s = floor(clip(3 * d_food + 15, 0, 29)). Single action "explore": ``policy[s, 0]`` =
P(explore | s); otherwise the robot rests at the nest. Oriented agent.
"""

from fractions import Fraction

from swarmkit.cases.base import CaseStudy
from swarmkit.controllers.forage import FOOD, FORAGE


def _third(k: int) -> str:
    f = Fraction(k, 3)
    return str(f.numerator) if f.denominator == 1 else f"{f.numerator}/{f.denominator}"


def state_label(s: int) -> str:
    """Label of food-difference bin s: the interval of d_food (food units) that maps to it."""
    if s == 0:
        return f"Δfood < {_third(-14)}"
    if s == 29:
        return f"Δfood ≥ {_third(14)}"
    return f"Δfood ∈ [{_third(s - 15)}, {_third(s - 14)})"


CASE = CaseStudy(
    name="C",
    title="Foraging",
    controller=FORAGE,
    state_labels=tuple(state_label(s) for s in range(30)),
    action_labels=("explore",),
    policy_kind="bernoulli",
    policy_meaning="policy[s, 0] = P(explore | nest food changed by bin s since the last decision)",
    fitness=FOOD,
    params={
        "decision_period": 201,  # steps (10.05 s) of the explore/rest timer
        "speed": 0.5,  # m/s explore speed
        "n_food": 100.0,  # food items in the arena (respawned on pick-up)
        "nest_radius": 3.6,  # m
        "food_radius": 1.8,  # m, pick-up range
        "nest_initial": 8.0,  # initial nest level (original 8; fitness is the change, so it only shifts logs)
        "explore_cost": 0.1,  # food eaten by an explorer per timer cycle
        "rest_cost": 0.001,  # food eaten per step by a resting robot at the nest
        "explore_initial_prob": 0.5,  # P(explore = true) at start (original: uninitialised ~ 50/50)
        "explore_yaw_std": 0.2,  # rad/s, std of an explorer's constant yaw rate
        "home_yaw_gain": 0.5,  # yaw rate = gain * bearing to the nest
        "bin_gain": 3.0,  # bins per food unit
        "bin_offset": 15.0,  # bin of a zero change
    },
    duration=500.0,
    train_max_robots=20,
    benchmark_robots=20,
    model1_hidden=100,
    # Paper Table 1 gives 1e-6 for its feed-forward network. C's Model 1 has memory (its F_g, the nest's food,
    # is a running sum): that network learns at 1e-5 (VS1 r 0.82 against 0.64 at 1e-6; the feed-forward one
    # 0.44 at 1e-5, 0.35 at 1e-6; docs/optimisation.md, "Model 1 with memory").
    model1_lr=1e-5,
    model1_architecture="memory",
)
