"""The settings of one evolution: one frozen dataclass, the only place their defaults live.

It is also the ``evolve`` step's ``Settings`` (:mod:`swarmkit.steps.evolve`): each field is declared with
:func:`swarmkit.settings.setting`, so the CLI options and the workflow's config paths (``evolution.*``)
derive from it. All fields but ``generations`` must match to resume a checkpoint.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields
from typing import Any

from swarmkit.errors import SwarmkitError
from swarmkit.settings import check_settings, setting
from swarmkit.sim.plan import parse_robots

VARIANTS = ("standard", "model-based")
DESIRED_METHODS = ("auto", "exhaustive", "ga")
PR_METHODS = ("exact", "ga")


@dataclass(frozen=True)
class EvolutionSettings:
    """Everything that defines one evolution.

    ``duration`` None is the case's duration (A/B 200 s, C 500 s). ``model1_lr`` 1e-3 rather than the case's
    rate (paper Table 1: 1e-5, C 1e-6; C's module now sets 1e-5 for its memory network, cases/c.py), which
    moves the network too little in one generation's few hundred Adam steps for S_des to mean anything
    early on, when the hybrid matters (None: the case's rate).
    ``pr_method`` picks the hybrid's PageRank optimiser: ``exact`` (policy iteration,
    :func:`swarmkit.optimize.mdp.optimize_exact`: the maximum of F_pr, or where it reports caveats, e.g.
    states without outgoing transitions early in the evolution, its best policy of deterministic rows) or
    ``ga`` (the original's GA, ``pr_population`` x ``pr_generations``, about 0.3 s per generation).
    ``model1_max_samples`` caps Model 1's pass over each new batch of runs (random samples of it): a
    paper-scale generation logs 200 000 (A/B) to 500 000 (C) samples, taken every 0.5 s and so strongly
    correlated within a run; 50 000 (100 per run) keep Model 1 at about 0.09 CPU-s per generation (196 Adam
    steps), within the hybrid's overhead budget of 25 % of a standard generation; they are every k-th logged
    instant of each run (:meth:`swarmkit.evolution.evaluation.Simulator.evaluate`). ``desired_generations``
    (100; the standalone S_des search runs 500) bounds the S_des GA of a case with more than 20 observed
    states (C), which would otherwise cost about 1 s per generation. ``trig_resync`` is the engine's
    (:class:`swarmkit.sim.engine.Batch`): N > 1 rotates the headings' cos and sin between exact recomputations
    every N steps, which changes bits but not the fitness distribution (tests/test_evolve.py;
    docs/fidelity.md, V10). Its default 20 makes B's and C's generations about 10 % cheaper (the evolutions
    are 90 % of ``reproduce-paper``); A's particle agents have no heading, so A's evolutions keep their bits.
    1 is the exact path of the engine's other users (datasets, benchmarks)."""

    variant: str = setting("standard", "evolution variant", choices=VARIANTS)
    generations: int | None = setting(
        None,
        "generations to run (None: the case's, paper Fig. 11: A and C 100, B1 and B2 300)",
        config="evolution.generations.{case}",
        minimum=1,
    )
    population: int = setting(100, "population size", config="evolution.population", minimum=2)
    reruns: int = setting(
        5, "simulations per individual and generation", config="evolution.reruns", minimum=1
    )
    robots: tuple[int, int] = setting(
        (10, 19),
        "swarm sizes LO-HI drawn uniformly per simulation (the original's np.random.randint(10, 20))",
        config="evolution.robots",
        minimum=1,
        metavar="LO-HI",
        parse=parse_robots,
        show=lambda lo_hi: "-".join(str(int(n)) for n in lo_hi),
    )
    duration: float | None = setting(
        None, "simulated time T [s]", config="case_overrides.{case}.duration", exclusive_minimum=0
    )
    arena: str = setting("square20", "square20 | square10 | random | wall file", config="evolution.arena")
    root_seed: int = setting(0, "root seed", flag="--seed", config="root_seed", minimum=0)
    rep: int = setting(0, "repetition index K", minimum=0)
    pr_population: int = setting(
        20, "the hybrid's PageRank GA population", config="evolution.pr_population", minimum=2
    )
    pr_generations: int = setting(
        500, "the hybrid's PageRank GA generations", config="evolution.pr_generations", minimum=0
    )
    pr_method: str = setting(
        "exact", "the hybrid's PageRank optimiser", config="evolution.pr_method", choices=PR_METHODS
    )
    desired_method: str = setting(
        "auto", "the hybrid's S_des search", config="evolution.desired_method", choices=DESIRED_METHODS
    )
    desired_generations: int = setting(
        100,
        "generations of the hybrid's S_des GA (where it is used: N > 20, case C)",
        config="evolution.desired_generations",
        minimum=0,
    )
    model1_batch_size: int = setting(
        256, "the hybrid's Model 1 mini-batch size", config="evolution.model1_batch_size", minimum=1
    )
    model1_epochs: int = setting(
        1,
        "the hybrid's Model 1 passes over each new batch of runs",
        config="evolution.model1_epochs",
        minimum=1,
    )
    model1_lr: float | None = setting(
        1e-3,
        "the hybrid's Model 1 Adam learning rate (None: the case's, paper Table 1)",
        config="evolution.model1_lr",
        exclusive_minimum=0,
    )
    model1_max_samples: int = setting(
        50_000,
        "the hybrid's Model 1 samples per pass, at most",
        config="evolution.model1_max_samples",
        minimum=1,
    )
    trig_resync: int = setting(
        20,
        "steps between exact recomputations of the headings' cos/sin in the evolutions (1: every step, the "
        "exact path; N > 1: rotated in between, about 10 % faster for B and C, other bits, same statistics: "
        "docs/fidelity.md, V10)",
        config="evolution.trig_resync",
        minimum=1,
    )

    def __post_init__(self) -> None:
        object.__setattr__(self, "robots", tuple(int(r) for r in self.robots))
        self.validate()

    def validate(self) -> None:
        """A SwarmkitError naming the first setting that is out of range: the types, choices and ranges
        declared with each field (:func:`swarmkit.settings.check_settings`), and LO <= HI."""
        check_settings(self, "evolution setting")
        if not self.robots[0] <= self.robots[1]:
            raise SwarmkitError(
                f"evolution setting robots={self.robots!r}: expected LO-HI with 1 <= LO <= HI"
            )

    @property
    def dataset(self) -> str:
        """The dataset name of the evolution's simulations in the seeding contract."""
        return f"evolution/{self.variant}/{self.rep}"

    def to_json(self) -> dict[str, Any]:
        d = asdict(self)
        d["robots"] = list(self.robots)
        return d

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> EvolutionSettings:
        known = {f.name for f in fields(cls)}
        kw = {k: v for k, v in d.items() if k in known}
        # A file-format rule, not a default: settings saved before trig_resync existed ran with the exact
        # headings, which is trig_resync 1 (so a checkpoint from then is not resumed with other numerics:
        # check_resumable compares them). The setting's default is the field's, above.
        kw.setdefault("trig_resync", 1)
        if "robots" in kw:
            kw["robots"] = tuple(kw["robots"])
        return cls(**kw)


__all__ = ["DESIRED_METHODS", "PR_METHODS", "VARIANTS", "EvolutionSettings"]
