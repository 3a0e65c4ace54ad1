"""What a case study is (the type; the registry that finds cases is :mod:`swarmkit.cases`).

A case study names its local-state space (with human-readable labels), its action set, the shape and meaning
of its policy, how the original's data generation drew random policies, its controller (compiled functions:
:class:`swarmkit.sim.controller.Controller`, with the case's parameter values) and its global fitness
(:class:`swarmkit.sim.controller.Fitness`). The engines (:mod:`swarmkit.sim`) read nothing else, so a new case
study is one module anywhere that defines a ``CASE`` (docs/own-task.md). A case without a controller is
data-only: its datasets come from elsewhere (``swarmkit import``) and nothing simulates it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import TYPE_CHECKING, Literal

import numpy as np

from swarmkit.errors import SwarmkitError

if TYPE_CHECKING:
    from swarmkit.sim.controller import Controller, Fitness

__all__ = ["CaseStudy", "PolicyKind", "data_only_message", "require_simulable"]

PolicyKind = Literal["bernoulli", "categorical"]


@dataclass(frozen=True)
class CaseStudy:
    """One case study of the paper (or a new one).

    Attributes:
        name: short name used everywhere (``"A"``, ``"B1"``...).
        title: one-line description for reports.
        controller: the compiled controller this case runs (:mod:`swarmkit.controllers` has the paper's),
            or None for a data-only case.
        state_labels: one label per local state, index = state id.
        action_labels: one label per action, index = action id.
        policy_kind: ``"bernoulli"`` when ``n_actions == 1`` and ``policy[s, 0]`` is the probability of taking
            the single action in state ``s`` (not taking it is the alternative); ``"categorical"`` when each
            row of the policy is a probability distribution over the actions.
        policy_meaning: what ``policy[s, a]`` means, in words.
        fitness: global fitness F_g, compiled over the run's arrays (None for a data-only case).
        params: the case's controller parameter values (they override the controller's defaults; a config
            may override them with :meth:`with_params`).
        duration: default simulated time T [s] of training and benchmark runs.
        train_max_robots: training swarm sizes are uniform on 1..train_max_robots.
        benchmark_robots: swarm size of the benchmark runs.
        model1_hidden: hidden-layer width of Model 1 (paper Table 1; no default: each case module says).
        model1_lr: Adam learning rate of Model 1 (paper Table 1; no default: each case module says). The
            one default of Model 1's rate in the workflow and the CLI (``model1.lr``, ``--lr``) is None,
            which means this value.
        model1_architecture: ``"feedforward"`` (the paper's network) or ``"memory"`` (fed moving averages
            of P_s too, for a fitness that depends on the swarm's past: :mod:`swarmkit.model1.memory`); the
            workflow's ``model1.architecture`` (None) means this value.
        evolution_generations: generations of the evolutions of Fig. 11 (paper: A and C 100, B1 and B2 300).
        benchmark_arena: arena of the benchmark runs (Figs. 7-8; the workflow's ``benchmark.arena`` of this
            case when the config names none): ``square20`` (the paper's), ``square10``, ``random`` or a wall
            file.
        edge_threshold: ``swarmkit inspect``'s edge threshold for this case when the workflow's
            ``inspect.threshold`` names none (None: the inspect step's default).
    """

    name: str
    title: str
    controller: Controller | None
    state_labels: tuple[str, ...]
    action_labels: tuple[str, ...]
    policy_kind: PolicyKind
    policy_meaning: str
    fitness: Fitness | None
    params: Mapping[str, float] = field(default_factory=dict)
    duration: float = 200.0
    train_max_robots: int = 30
    benchmark_robots: int = 30
    model1_hidden: int = field(kw_only=True)
    model1_lr: float = field(kw_only=True)
    model1_architecture: str = "feedforward"
    evolution_generations: int = 100
    benchmark_arena: str = "square20"
    edge_threshold: float | None = None

    def __post_init__(self) -> None:
        from swarmkit.sim import behaviour as BH

        object.__setattr__(self, "params", MappingProxyType(dict(self.params)))
        if isinstance(self.controller, BH.Behaviour):  # the paper's terms, compiled for the engines
            from swarmkit.sim.codegen import compile_behaviour, compile_fitness

            behaviour = self.controller
            object.__setattr__(self, "controller", compile_behaviour(behaviour))
            if isinstance(self.fitness, BH.Fitness):
                object.__setattr__(self, "fitness", compile_fitness(self.fitness, behaviour))
        if isinstance(self.fitness, BH.Fitness):
            raise SwarmkitError(
                f"case {self.name}: fitness {self.fitness.name!r} is written over a behaviour's fields; its "
                "controller must be a swarmkit.sim.behaviour.Behaviour"
            )
        if self.policy_kind == "bernoulli" and self.n_actions != 1:
            raise ValueError(f"case {self.name}: a bernoulli policy has exactly one action")
        if (self.controller is None) != (self.fitness is None):
            raise SwarmkitError(
                f"case {self.name}: a controller and a fitness go together (both, or neither for a "
                "data-only case)"
            )
        if self.controller is not None:
            self.controller.pack(self.params, f"case {self.name}")  # unknown, missing or bad values fail here
            problems = self.controller.case_check(self) if self.controller.case_check else []
            if problems:
                raise SwarmkitError(f"case {self.name}: " + "; ".join(problems))

    @property
    def agent(self) -> str | None:
        """The controller's agent: ``"particle"`` (global-frame velocity command, box-clipped at 1 m/s) or
        ``"oriented"`` (forward speed clipped at 0.5 m/s plus an unclipped yaw rate); None when data-only."""
        return None if self.controller is None else self.controller.agent

    @property
    def simulable(self) -> bool:
        """Whether swarmkit can simulate this case (False: a data-only case, whose datasets are imported)."""
        return self.controller is not None

    @property
    def n_states(self) -> int:
        return len(self.state_labels)

    @property
    def n_actions(self) -> int:
        return len(self.action_labels)

    @property
    def policy_shape(self) -> tuple[int, int]:
        return (self.n_states, self.n_actions)

    def random_policy(self, rng: np.random.Generator) -> np.ndarray:
        """A random policy drawn as the original's data generation did.

        Entries are i.i.d. U[0, 1); for a categorical policy each row is then divided by its sum (which is
        *not* uniform on the simplex: a fidelity row). Returns float64 of shape :attr:`policy_shape`.
        """
        policy = rng.random(self.policy_shape)
        if self.policy_kind == "categorical":
            policy /= policy.sum(axis=1, keepdims=True)
        return policy

    def with_params(self, **overrides: float) -> CaseStudy:
        """A copy with some controller parameters changed; unknown names are rejected."""
        known = set(self.params) | (set(self.controller.params) if self.controller is not None else set())
        unknown = sorted(set(overrides) - known)
        if unknown:
            raise SwarmkitError(
                f"case {self.name}: unknown controller parameter(s) {', '.join(unknown)}; "
                f"expected one of {', '.join(sorted(known))}"
            )
        return replace(self, params={**self.params, **overrides})


# --- the one check that a case can be simulated, and its one message ---------------------------------------
# A data-only case (``controller is None``: it declares its states, actions, labels and policy kind only) gets
# its datasets from ``swarmkit import``; every step that needs a simulator (simulate, benchmark, evolve,
# online, animate, compare-engines) calls :func:`require_simulable` before it writes anything, so the user
# sees this sentence instead of an engine error about a controller named ``None``.


def data_only_message(name: str, step: str | None = None) -> str:
    """The sentence for a data-only case asked to simulate (``step``: the command, for the reader)."""
    what = f"{step}: " if step else ""
    return (
        f"{what}case {name!r} is data-only (no controller): it cannot be simulated; "
        "import its runs with swarmkit import"
    )


def require_simulable(case: CaseStudy, step: str | None = None) -> CaseStudy:
    """``case`` itself when swarmkit can simulate it; a SwarmkitError naming it when it is data-only."""
    if not case.simulable:
        raise SwarmkitError(data_only_message(case.name, step))
    return case
