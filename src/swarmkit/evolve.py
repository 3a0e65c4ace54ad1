"""Standard evolution and the model-based hybrid evolution (paper sections "Swarm performance evaluation of
optimized policy" and "Hybrid approach with an evolutionary algorithm"; Fig. 11).

**Standard evolution** is the original's ``main_evolve.py`` (``original-pipeline.md`` §7.1): a DEAP genetic
algorithm over policy genomes (N·M genes in [0, 1], reshaped row-major to (N, M), rows normalised for a
categorical case, :func:`swarmkit.pagerank.decode_genome`). An individual's fitness is the mean final F_g(T)
of ``reruns`` (5) simulations with swarm sizes U{10..19} in ``square20`` for T = the case's duration. The
operators are the original's: tournament of 3, ``cxUniform(indpb=0.1)`` on consecutive pairs with
probability 0.5, ``mutPolynomialBounded(eta=0.1, low=0, up=1, indpb=0.1)`` with probability 0.2, every
offspring re-evaluated each generation (the fitness is noisy), the whole population replaced (no elitism).
The initial population is evaluated but not recorded; the logbook has one row per generation 1..G (mean,
std, max, min of the population's fitness), as the original's stats list.

**Model-based hybrid** is the original's ``main_mbe.py`` (§7.2) with two defects fixed. Identical, plus, after
each generation's offspring are evaluated:

1. their runs' transition counts are added to a cumulative Model 2 (:class:`swarmkit.model2.TransitionModel`)
   and their runs' (P_s, F_g) samples train a persistent Model 1 (:class:`swarmkit.model1.MicroMacroModel`);
   the initial population's runs feed both models too (as in the original);
2. S_des is extracted from Model 1 over the local states observed so far
   (:func:`swarmkit.desired.desired_states`), and a policy is optimised for it on the cumulative Model 2
   (:func:`swarmkit.optimize.optimize_policy`, the original's population 20 x 500 generations);
3. that model-based individual is evaluated like any other (same reruns, fresh run seeds) and **replaces the
   worst** offspring (the original replaced the last one, ``pop[-1]``, whatever its fitness: fidelity row);
4. the model-based individual's own runs also feed both models (the original deleted their logs before the
   models were updated: fidelity row).

So one member of every recorded generation holds the model-based policy (the paper: "at all times"), and the
logbook's statistics include it, as the original's did.

**How Model 1 is retrained** (our choice; the original trained one persistent network with batch size 1,
lr 1e-6, one time-ordered pass over each new run's samples): one persistent network with the case's
Table-1 width, given one more pass over the samples of each newly simulated batch of runs (a generation's
offspring; the model-based individual's runs), shuffled across the whole batch, in mini-batches of
``model1_batch_size`` (256) with Adam at ``model1_lr`` (1e-3; the paper's Table-1 rates, 1e-5 and 1e-6,
move the network too little in one generation's ~800 steps for S_des to mean anything early on, which is
when the hybrid matters), at most ``model1_max_samples`` (200 000) samples per pass, drawn at random. The
target is standardised with the first batch's (the initial population's) mean and standard deviation, then
kept fixed. Nothing is retrained from scratch. Measured (``benchmarks/bench_evolve.py``, E2): about 0.5 s
of Model 1 per paper-scale generation of A or B1 (790 Adam steps), the S_des search and the PageRank GA
about 0.3 s, against 1.5-2 s of simulation.

**Randomness.** The GA's operators draw from Python's global :mod:`random` (DEAP uses it); the evolution keeps
a private state, seeded from ``(root_seed, case, rep)`` (not from the variant, so the standard and the
model-based evolution of one ``rep`` start from the same initial population: a paired comparison), swapped
into :mod:`random` only around DEAP calls and swapped out again afterwards. Simulation ``j`` of the evolution
(a global counter over generations, individuals and reruns) uses
``run_seed(root_seed, case, "evolution/<variant>/<rep>", j)``: its swarm size comes from its ``swarm_size``
stream, its arena from its ``arena`` stream. The hybrid's optimiser seeds (S_des GA, PageRank GA, Model 1's
initial weights and batch order) come from a numpy generator seeded from
``(root_seed, case, "evolution/<variant>/models", rep)``. Same settings, same seed -> identical logbook.

**Checkpoints** (no pickle): one zip file, written atomically after every generation, holding ``state.json``
(settings, generation, logbook, the private Python ``random`` state, the numpy generator's state, the run
counter) and ``.npy`` members (population genes and fitnesses; for the hybrid the cumulative counts and Model
1's parameters and optimiser state). :func:`evolve` with ``resume=True`` continues from it, and gives the
same logbook as an uninterrupted run with the same seed.
"""

from __future__ import annotations

import contextlib
import functools
import io
import json
import math
import os
import random
import time
import zipfile
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from swarmkit import ga, seeding
from swarmkit.cases.base import CaseStudy
from swarmkit.data.io import atomic_path
from swarmkit.errors import SwarmkitError
from swarmkit.pagerank import decode_genome

VARIANTS = ("standard", "model-based")

#: The original's GA operators for the standard evolution (original-pipeline.md §4.3, §7.1).
#: Columns of the logbook CSV (the contract of ``swarmkit figure evolution``), then extra columns.
LOGBOOK_COLUMNS = ("variant", "seed", "generation", "mean", "std", "max", "min")
LOGBOOK_EXTRA = ("root_seed", "rep", "simulations", "model_based_fitness", "wall_s")

CHECKPOINT_FORMAT = "swarmkit.evolution-checkpoint"
CHECKPOINT_VERSION = 1


# ---------------------------------------------------------------------------------------------- settings
@dataclass(frozen=True)
class EvolutionSettings:
    """Everything that defines one evolution (all but ``generations`` must match to resume a checkpoint).

    Attributes:
        variant: ``"standard"`` or ``"model-based"``.
        generations: generations to run (the logbook gets rows 1..generations).
        population: individuals per generation (paper: 100).
        reruns: simulations per individual and generation; fitness = their mean F_g(T) (paper: 5).
        robots: (lo, hi) swarm sizes, inclusive, uniform per simulation (original: U{10..19}).
        duration: simulated time T [s]; None: the case's duration (A/B 200 s, C 500 s).
        arena: arena of the simulations (``square20``; ``random`` draws one per simulation).
        root_seed: the root seed of every random draw.
        rep: index of the repetition (several evolutions with one root seed).
        pr_population, pr_generations: the PageRank GA of the hybrid (original: 20, 500).
        desired_method: S_des extraction (``auto`` | ``exhaustive`` | ``ga``), hybrid only.
        model1_batch_size: mini-batch of Model 1's pass over each new batch of runs, hybrid only.
        model1_epochs: passes over each new batch of runs, hybrid only.
        model1_lr: Adam learning rate of the hybrid's Model 1 (1e-3: see the module docstring); None: the
            case's rate of paper Table 1 (1e-5, C 1e-6), which learns little in one generation's steps.
        model1_max_samples: at most this many samples (drawn at random) per pass over a batch of runs,
            hybrid only: bounds Model 1's cost per generation (a paper-scale generation of A/B logs 200 000
            samples, of C 500 000).
    """

    variant: str = "standard"
    generations: int = 100
    population: int = 100
    reruns: int = 5
    robots: tuple[int, int] = (10, 19)
    duration: float | None = None
    arena: str = "square20"
    root_seed: int = 0
    rep: int = 0
    pr_population: int = 20
    pr_generations: int = 500
    desired_method: str = "auto"
    model1_batch_size: int = 256
    model1_epochs: int = 1
    model1_lr: float | None = 1e-3
    model1_max_samples: int = 200_000

    def __post_init__(self) -> None:
        object.__setattr__(self, "robots", tuple(int(r) for r in self.robots))
        self.validate()

    def validate(self) -> None:
        """A SwarmkitError naming the first setting that is out of range."""
        if self.variant not in VARIANTS:
            raise SwarmkitError(f"variant {self.variant!r}: expected one of {', '.join(VARIANTS)}")
        for name, low in (
            ("generations", 0),
            ("population", 2),
            ("reruns", 1),
            ("rep", 0),
            ("root_seed", 0),
            ("pr_population", 2),
            ("pr_generations", 0),
            ("model1_batch_size", 1),
            ("model1_epochs", 1),
            ("model1_max_samples", 1),
        ):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < low:
                raise SwarmkitError(f"evolution setting {name}={value!r}: expected an integer >= {low}")
        if len(self.robots) != 2 or not 1 <= self.robots[0] <= self.robots[1]:
            raise SwarmkitError(
                f"evolution setting robots={self.robots!r}: expected LO-HI with 1 <= LO <= HI"
            )
        if self.duration is not None and not (
            isinstance(self.duration, int | float) and math.isfinite(self.duration) and self.duration > 0
        ):
            raise SwarmkitError(
                f"evolution setting duration={self.duration!r}: expected a positive number of s"
            )
        if self.model1_lr is not None and not (
            isinstance(self.model1_lr, int | float) and math.isfinite(self.model1_lr) and self.model1_lr > 0
        ):
            raise SwarmkitError(f"evolution setting model1_lr={self.model1_lr!r}: expected a positive number")
        if self.desired_method not in ("auto", "exhaustive", "ga"):
            raise SwarmkitError(
                f"evolution setting desired_method={self.desired_method!r}: expected auto, exhaustive or ga"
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
        if "robots" in kw:
            kw["robots"] = tuple(kw["robots"])
        return cls(**kw)


def parse_robots(text: str) -> tuple[int, int]:
    """``"10-19"`` -> (10, 19); ``"15"`` -> (15, 15)."""
    parts = str(text).split("-")
    try:
        if len(parts) == 1:
            lo = hi = int(parts[0])
        elif len(parts) == 2:
            lo, hi = int(parts[0]), int(parts[1])
        else:
            raise ValueError
    except ValueError:
        raise SwarmkitError(
            f"--robots {text!r}: expected a swarm size N or a range LO-HI (e.g. 10-19)"
        ) from None
    if not 1 <= lo <= hi:
        raise SwarmkitError(f"--robots {text!r}: expected 1 <= LO <= HI")
    return lo, hi


# ---------------------------------------------------------------------------------------------- DEAP glue
def _random_state_to_json(state: tuple) -> list:
    version, internal, gauss = state
    return [version, list(internal), gauss]


def _random_state_from_json(data: Sequence) -> tuple:
    version, internal, gauss = data
    return (int(version), tuple(int(x) for x in internal), gauss)


def vary(genes: np.ndarray, fitness: np.ndarray, rng: random.Random) -> np.ndarray:
    """One generation of the original's variation: tournament 3, cxUniform, polynomial-bounded mutation.

    ``genes`` (P, L) and ``fitness`` (P,) are the current population; returns the offspring's genes (P, L).
    Every offspring is re-evaluated by the caller (no fitness is inherited: the fitness is noisy).
    """
    with ga.private_random(rng):
        pop = []
        for g, f in zip(genes.tolist(), fitness.tolist(), strict=True):
            ind = ga.Individual(g)
            ind.fitness.values = (f,)
            pop.append(ind)
        offspring = ga.offspring(pop)
    return np.array(offspring, dtype=np.float64).reshape(genes.shape)


def initial_genes(population: int, length: int, rng: random.Random) -> np.ndarray:
    """The original's initial population: i.i.d. ``random.random()`` genes (U[0, 1))."""
    with ga.private_random(rng):
        rows = [[random.random() for _ in range(length)] for _ in range(population)]
    return np.array(rows, dtype=np.float64).reshape(population, length)


def _ga_seed(settings: EvolutionSettings, case: str) -> int:
    seq = np.random.SeedSequence(
        settings.root_seed,
        spawn_key=(seeding.stable_id(case), seeding.stable_id("evolution/ga"), settings.rep),
    )
    return int.from_bytes(seq.generate_state(4, dtype=np.uint64).tobytes(), "little")


def _models_rng(settings: EvolutionSettings, case: str) -> np.random.Generator:
    seq = np.random.SeedSequence(
        settings.root_seed,
        spawn_key=(
            seeding.stable_id(case),
            seeding.stable_id(f"evolution/{settings.variant}/models"),
            settings.rep,
        ),
    )
    return seeding.rng(seq)


# ---------------------------------------------------------------------------------------------- simulations
class _ArenaSource:
    """One shared arena for a fixed spec; a fresh seeded one per run for ``"random"``."""

    def __init__(self, spec: str) -> None:
        self.spec = spec
        self._fixed: Any = None

    def get(self, rng: np.random.Generator) -> Any:
        from swarmkit.sim.arenas import make_arena

        if self.spec == "random":
            return make_arena(self.spec, rng)
        if self._fixed is None:
            self._fixed = make_arena(self.spec, rng)
        return self._fixed


def run_samples(result: Any, n_states: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """Model 1's samples of every run of a BatchResult: per run ``(P_s (n, N), F_g (n,))``.

    The same arrays :func:`swarmkit.data.samples.state_fractions` builds from a log table: P_s is the fraction
    of the robots *that have a state* per state (state -1 and padding left out), and samples where no robot
    has a state are dropped.
    """
    state = np.asarray(result.log_state)
    n_runs, n_samples = state.shape[:2]
    if n_samples == 0:
        return [(np.zeros((0, n_states)), np.zeros(0)) for _ in range(n_runs)]
    width = n_states + 1
    flat = state.reshape(n_runs * n_samples, -1).astype(np.int64) + 1  # -1 -> column 0
    index = flat + (np.arange(n_runs * n_samples, dtype=np.int64) * width)[:, None]
    counts = np.bincount(index.ravel(), minlength=n_runs * n_samples * width)
    counts = counts.reshape(n_runs, n_samples, width)[:, :, 1:].astype(np.float64)
    totals = counts.sum(axis=2)
    fit = np.asarray(result.log_fitness, dtype=np.float64)
    out = []
    for r in range(n_runs):
        keep = totals[r] > 0
        out.append((counts[r, keep] / totals[r, keep, None], fit[r, keep]))
    return out


@dataclass
class Evaluation:
    """Fitness of some individuals and what their simulations produced."""

    fitness: np.ndarray  # (n_individuals,) mean F_g(T) over the reruns
    run_fitness: np.ndarray  # (n_individuals, reruns)
    counts: np.ndarray | None  # (n_runs, M + 1, N, N) when logs were asked for
    samples: list[tuple[np.ndarray, np.ndarray]] | None  # Model 1 samples per run


class Simulator:
    """Evaluates individuals by simulation, with run seeds from the evolution's global run counter."""

    def __init__(self, case: CaseStudy, settings: EvolutionSettings) -> None:
        self.case = case
        self.settings = settings
        self.duration = float(settings.duration if settings.duration is not None else case.duration)
        self._arenas = _ArenaSource(settings.arena)

    def specs(self, policies: Sequence[np.ndarray], first_run: int) -> list[Any]:
        """RunSpecs for ``reruns`` runs of each policy, run indices ``first_run, first_run + 1, ...``."""
        from swarmkit.sim.engine import RunSpec

        s = self.settings
        lo, hi = s.robots
        out = []
        j = first_run
        for pol in policies:
            for _ in range(s.reruns):
                streams = seeding.run_streams(seeding.run_seed(s.root_seed, self.case.name, s.dataset, j))
                n = int(seeding.rng(streams["swarm_size"]).integers(lo, hi + 1))
                arena = self._arenas.get(seeding.rng(streams["arena"]))
                # A fresh sequence for the engine (the one above has spawned its streams already).
                seq = seeding.run_seed(s.root_seed, self.case.name, s.dataset, j)
                out.append(RunSpec(n_robots=n, policy=pol, arena=arena, seed=seq))
                j += 1
        return out

    def evaluate(self, genes: np.ndarray, first_run: int, *, models: bool) -> Evaluation:
        """All ``len(genes) x reruns`` simulations in one engine call (both cores)."""
        from swarmkit.sim.engine import simulate

        n, m = self.case.n_states, self.case.n_actions
        policies = [decode_genome(g, n, m) for g in np.atleast_2d(genes)]
        result = simulate(self.case, self.specs(policies, first_run), self.duration, log=models)
        runs = np.asarray(result.fitness, dtype=np.float64).reshape(len(policies), self.settings.reruns)
        return Evaluation(
            fitness=runs.mean(axis=1),
            run_fitness=runs,
            counts=np.asarray(result.counts) if models else None,
            samples=run_samples(result, n) if models else None,
        )


# ---------------------------------------------------------------------------------------------- the models
# Model 1 in the hybrid: a persistent network trained a little more on every new batch of runs.
@contextlib.contextmanager
def _torch_threads(n: int) -> Iterator[None]:
    import torch

    old = torch.get_num_threads()
    torch.set_num_threads(n)
    try:
        yield
    finally:
        torch.set_num_threads(old)


@functools.cache
def _fused_adam() -> dict[str, bool]:
    """Fused CPU Adam where this torch has it: the same update rule at about half the per-step cost."""
    import torch

    try:
        p = torch.nn.Parameter(torch.zeros(1))
        p.grad = torch.zeros(1)
        torch.optim.Adam([p], lr=1e-3, fused=True).step()
    except (RuntimeError, TypeError):
        return {}
    return {"fused": True}


class Model1Stream:
    """A :class:`swarmkit.model1.MicroMacroModel` whose network and Adam state persist across generations.

    ``MicroMacroModel.fit`` trains a new network from scratch; the hybrid instead keeps one network (as the
    original did) and gives it one more pass (``model1_epochs``) over the samples of each newly simulated
    batch of runs, shuffled across the batch, in mini-batches of ``model1_batch_size``. The target is
    standardised with the mean and standard deviation of the first batch (the initial population's runs)
    and that scaling is then kept fixed, so that later batches refine, rather than rescale, the network.
    :attr:`model` is a MicroMacroModel whose ``net_`` is the live network, ready for
    :func:`swarmkit.desired.desired_states`.
    """

    def __init__(self, case: CaseStudy, settings: EvolutionSettings, seed: int) -> None:
        import torch

        from swarmkit.model1 import MLP, MicroMacroModel

        lr = settings.model1_lr if settings.model1_lr is not None else case.model1_lr
        self.model = MicroMacroModel(
            case.n_states,
            hidden=case.model1_hidden,
            lr=float(lr),
            batch_size=settings.model1_batch_size,
            epochs=settings.model1_epochs,
            seed=int(seed % 2**31),
            case=case.name,
            keep_snapshots=False,
        )
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(self.model.seed)
            net = MLP(case.n_states, case.model1_hidden, self.model.layers, self.model.tied_hidden)
        self.net = net
        self.opt = torch.optim.Adam(net.parameters(), lr=float(lr), **_fused_adam())
        self.scaled = False
        self.n_steps = 0
        self.max_samples = int(settings.model1_max_samples)
        self.model.net_ = net
        self.model.target_mean_ = 0.0
        self.model.target_std_ = 1.0

    def train(self, samples: Sequence[tuple[np.ndarray, np.ndarray]], seed: int) -> int:
        """One pass (per epoch) over the samples of a batch of runs (at most ``model1_max_samples`` of
        them, drawn at random); returns the number of samples of the batch."""
        import torch
        from torch import nn

        runs = [(p, f) for p, f in samples if len(p)]
        if not runs:
            return 0
        x = torch.from_numpy(np.concatenate([p for p, _ in runs]).astype(np.float32))
        y_np = np.concatenate([f for _, f in runs])
        if not self.scaled:
            std = float(y_np.std())
            self.model.target_mean_ = float(y_np.mean())
            self.model.target_std_ = std if std > 0 else 1.0
            self.scaled = True
        y = torch.from_numpy(((y_np - self.model.target_mean_) / self.model.target_std_).astype(np.float32))
        n = x.shape[0]
        bs = self.model.batch_size
        gen = torch.Generator().manual_seed(int(seed % 2**63))
        with _torch_threads(1):
            for _ in range(self.model.epochs):
                order = torch.randperm(n, generator=gen)[: self.max_samples]
                xs, ys = x[order], y[order]
                for i in range(0, len(order), bs):
                    self.opt.zero_grad(set_to_none=True)
                    loss = nn.functional.mse_loss(self.net(xs[i : i + bs]), ys[i : i + bs])
                    loss.backward()
                    self.opt.step()
                    self.n_steps += 1
        return int(n)

    def state(self) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
        """JSON scalars and arrays (weights, Adam moments) that :meth:`load_state` restores exactly."""
        arrays = {f"net/{k}": v.detach().numpy().copy() for k, v in self.net.state_dict().items()}
        opt = self.opt.state_dict()
        names: dict[str, list[str]] = {}
        for idx, st in opt["state"].items():
            names[str(idx)] = sorted(st)
            for key, value in st.items():
                arrays[f"adam/{idx}/{key}"] = np.asarray(
                    value.detach().numpy() if hasattr(value, "numpy") else value
                )
        meta = {
            "target_mean": self.model.target_mean_,
            "target_std": self.model.target_std_,
            "scaled": self.scaled,
            "n_steps": self.n_steps,
            "adam_state": names,
        }
        return meta, arrays

    def load_state(self, meta: Mapping[str, Any], arrays: Mapping[str, np.ndarray]) -> None:
        import torch

        sd = {
            k[len("net/") :]: torch.from_numpy(np.array(v)) for k, v in arrays.items() if k.startswith("net/")
        }
        self.net.load_state_dict(sd)
        opt = self.opt.state_dict()
        opt["state"] = {
            int(idx): {key: torch.from_numpy(np.array(arrays[f"adam/{idx}/{key}"])) for key in keys}
            for idx, keys in meta["adam_state"].items()
        }
        self.opt.load_state_dict(opt)
        self.model.target_mean_ = float(meta["target_mean"])
        self.model.target_std_ = float(meta["target_std"])
        self.scaled = bool(meta["scaled"])
        self.n_steps = int(meta["n_steps"])


class HybridModels:
    """The hybrid's cumulative Model 2 counts, persistent Model 1 and the local states observed so far."""

    def __init__(self, case: CaseStudy, settings: EvolutionSettings, rng: np.random.Generator) -> None:
        self.case = case
        self.settings = settings
        n, m = case.n_states, case.n_actions
        self.counts = np.zeros((m + 1, n, n), dtype=np.int64)
        self.observed = np.zeros(n, dtype=bool)  # states some robot held at some logged instant
        self.n_runs = 0
        self.n_samples = 0
        self.model1 = Model1Stream(case, settings, int(rng.integers(2**63)))
        self.seconds = {"model1": 0.0, "desired": 0.0, "optimize": 0.0}

    def add(self, ev: Evaluation, rng: np.random.Generator) -> None:
        """Add a batch of runs: counts to Model 2, samples to Model 1 (one more pass), observed states."""
        if ev.counts is None or ev.samples is None:
            raise ValueError("the hybrid needs the runs' counts and logs (evaluate with models=True)")
        self.counts += ev.counts.sum(axis=0)
        self.n_runs += ev.counts.shape[0]
        for p, _ in ev.samples:
            if len(p):
                self.observed |= p.max(axis=0) > 0
        t0 = time.perf_counter()
        self.n_samples += self.model1.train(ev.samples, int(rng.integers(2**63)))
        self.seconds["model1"] += time.perf_counter() - t0

    def model2(self) -> Any:
        """Model 2 of every run so far (a :class:`swarmkit.model2.TransitionModel`)."""
        from swarmkit.model2 import TransitionModel

        return TransitionModel(case=self.case.name).fit(self.counts[None])

    def policy(self, rng: np.random.Generator) -> tuple[np.ndarray, dict[str, Any]]:
        """The PR-optimised policy of the current models: S_des from Model 1, then the PageRank GA.

        S_des is searched over the states observed in the logs so far (as the standalone pipeline does over
        its training data). Without any information yet (no state logged, no transition counted: only in
        degenerate tiny settings) the policy is the mean random policy, and ``info["fallback"]`` says so.
        """
        from swarmkit.desired import desired_states
        from swarmkit.model2 import mean_random_policy
        from swarmkit.optimize import optimize_policy

        des_seed = int(rng.integers(2**63))
        pr_seed = int(rng.integers(2**63))
        model2 = self.model2()
        usable = self.observed & model2.observed_
        if not usable.any() or self.n_samples == 0:
            policy = mean_random_policy(self.case.n_states, self.case.n_actions)
            return policy, {"desired": [], "fpr": float("nan"), "fallback": "no information yet"}
        t0 = time.perf_counter()
        des = desired_states(
            self.model1.model,
            np.flatnonzero(self.observed),
            method=self.settings.desired_method,
            seed=des_seed,
        )
        t1 = time.perf_counter()
        result = optimize_policy(
            model2,
            des.desired,
            seed=pr_seed,
            population=self.settings.pr_population,
            generations=self.settings.pr_generations,
            progress=False,
        )
        t2 = time.perf_counter()
        self.seconds["desired"] += t1 - t0
        self.seconds["optimize"] += t2 - t1
        info = {
            "desired": [int(s) for s in des.desired],
            "predicted_fitness": float(des.predicted_fitness),
            "fpr": float(result.fitness),
        }
        return np.asarray(result.policy, dtype=np.float64), info

    # -------------------------------------------------------------- checkpoint
    def state(self) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
        m1_meta, m1_arrays = self.model1.state()
        meta = {
            "n_runs": self.n_runs,
            "n_samples": self.n_samples,
            "observed": self.observed.tolist(),
            "model1": m1_meta,
            "seconds": self.seconds,
        }
        arrays = {"hybrid/counts": self.counts}
        arrays.update({f"model1/{k}": v for k, v in m1_arrays.items()})
        return meta, arrays

    def load_state(self, meta: Mapping[str, Any], arrays: Mapping[str, np.ndarray]) -> None:
        self.counts = np.asarray(arrays["hybrid/counts"], dtype=np.int64).copy()
        self.n_runs = int(meta["n_runs"])
        self.n_samples = int(meta["n_samples"])
        self.observed = np.asarray(meta["observed"], dtype=bool)
        self.seconds = {k: float(v) for k, v in meta.get("seconds", self.seconds).items()}
        prefix = "model1/"
        self.model1.load_state(
            meta["model1"], {k[len(prefix) :]: v for k, v in arrays.items() if k.startswith(prefix)}
        )


# ---------------------------------------------------------------------------------------------- state
@dataclass
class EvolutionState:
    """Where an evolution stands after ``generation`` generations (what a checkpoint holds)."""

    settings: EvolutionSettings
    case: str
    generation: int
    genes: np.ndarray  # (P, L)
    fitness: np.ndarray  # (P,)
    logbook: list[dict[str, Any]]
    run_counter: int
    ga_random: random.Random
    models_rng: np.random.Generator
    model_based_index: int = -1  # index of the model-based individual in the population (-1: none yet)
    model_based_info: dict[str, Any] = field(default_factory=dict)
    model_based_policy: np.ndarray | None = None  # (N, M) the latest model-based policy
    models: HybridModels | None = None
    case_params: dict[str, float] = field(default_factory=dict)


@dataclass
class EvolutionResult:
    """The outcome of :func:`evolve`.

    Attributes:
        logbook: DataFrame with :data:`LOGBOOK_COLUMNS` + :data:`LOGBOOK_EXTRA`, one row per generation.
        best_policy: (N, M) policy of the final population's best individual; best_fitness its fitness.
        state: the final :class:`EvolutionState` (population, models...).
    """

    logbook: pd.DataFrame
    best_policy: np.ndarray
    best_fitness: float
    best_index: int
    state: EvolutionState


def _logbook_frame(rows: Sequence[Mapping[str, Any]]) -> pd.DataFrame:
    cols = [*LOGBOOK_COLUMNS, *LOGBOOK_EXTRA]
    if not rows:
        return pd.DataFrame({c: pd.Series(dtype=object) for c in cols})
    return pd.DataFrame([{c: r.get(c) for c in cols} for r in rows], columns=cols)


# ---------------------------------------------------------------------------------------------- checkpoint
def save_checkpoint(path: str | os.PathLike[str], state: EvolutionState) -> Path:
    """Write the evolution's state atomically as one zip: ``state.json`` + ``.npy`` arrays (no pickle)."""
    meta: dict[str, Any] = {
        "format": CHECKPOINT_FORMAT,
        "version": CHECKPOINT_VERSION,
        "case": state.case,
        "case_params": state.case_params,
        "settings": state.settings.to_json(),
        "generation": state.generation,
        "run_counter": state.run_counter,
        "logbook": state.logbook,
        "python_random_state": _random_state_to_json(state.ga_random.getstate()),
        "numpy_state": state.models_rng.bit_generator.state,
        "model_based_index": state.model_based_index,
        "model_based_info": state.model_based_info,
    }
    arrays = {"genes": state.genes, "fitness": state.fitness}
    if state.model_based_policy is not None:
        arrays["model_based_policy"] = state.model_based_policy
    if state.models is not None:
        hmeta, harrays = state.models.state()
        meta["hybrid"] = hmeta
        arrays.update(harrays)
    meta["arrays"] = sorted(arrays)
    target = Path(path)
    with atomic_path(target) as tmp:
        with zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_DEFLATED) as zf:
            zf.writestr("state.json", json.dumps(meta, indent=1))
            for name, arr in arrays.items():
                buf = io.BytesIO()
                np.save(buf, np.ascontiguousarray(arr), allow_pickle=False)
                zf.writestr(f"{name}.npy", buf.getvalue())
    return target


def read_checkpoint(path: str | os.PathLike[str]) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """The JSON state and the arrays of a checkpoint; a SwarmkitError naming the file if it is not one."""
    p = Path(path)
    if not p.is_file():
        raise SwarmkitError(f"checkpoint {p} does not exist; run without --resume to start a new evolution")
    try:
        with zipfile.ZipFile(p) as zf:
            meta = json.loads(zf.read("state.json"))
            if not isinstance(meta, dict) or meta.get("format") != CHECKPOINT_FORMAT:
                raise SwarmkitError(f"checkpoint {p}: key 'format' is not {CHECKPOINT_FORMAT!r}")
            if meta.get("version") != CHECKPOINT_VERSION:
                raise SwarmkitError(
                    f"checkpoint {p}: version {meta.get('version')!r}; expected {CHECKPOINT_VERSION}"
                )
            arrays = {}
            for name in meta.get("arrays", []):
                with zf.open(f"{name}.npy") as fh:
                    arrays[name] = np.load(io.BytesIO(fh.read()), allow_pickle=False)
    except (zipfile.BadZipFile, KeyError, ValueError, OSError) as exc:
        raise SwarmkitError(f"checkpoint {p} is not a readable evolution checkpoint ({exc})") from None
    return meta, arrays


def _check_resumable(
    path: Path, meta: Mapping[str, Any], case: CaseStudy, settings: EvolutionSettings
) -> None:
    if meta.get("case") != case.name:
        raise SwarmkitError(f"checkpoint {path} is for case {meta.get('case')!r}, not case {case.name!r}")
    saved = EvolutionSettings.from_json(meta["settings"]).to_json()
    wanted = settings.to_json()
    for key in wanted:
        if key != "generations" and saved.get(key) != wanted[key]:
            raise SwarmkitError(
                f"checkpoint {path}: setting {key} is {saved.get(key)!r}, but {wanted[key]!r} was asked for; "
                "resume with the same settings or start a new checkpoint"
            )
    if meta.get("case_params") != {k: float(v) for k, v in case.params.items()}:
        raise SwarmkitError(
            f"checkpoint {path}: the case's controller parameters differ from the checkpoint's"
        )


# ---------------------------------------------------------------------------------------------- evolution
def _new_state(case: CaseStudy, settings: EvolutionSettings) -> EvolutionState:
    ga = random.Random(_ga_seed(settings, case.name))
    models_rng = _models_rng(settings, case.name)
    length = case.n_states * case.n_actions
    genes = initial_genes(settings.population, length, ga)
    return EvolutionState(
        settings=settings,
        case=case.name,
        generation=0,
        genes=genes,
        fitness=np.full(settings.population, np.nan),
        logbook=[],
        run_counter=0,
        ga_random=ga,
        models_rng=models_rng,
        models=HybridModels(case, settings, models_rng) if settings.variant == "model-based" else None,
        case_params={k: float(v) for k, v in case.params.items()},
    )


def _restore_state(
    path: Path,
    meta: Mapping[str, Any],
    arrays: Mapping[str, np.ndarray],
    case: CaseStudy,
    settings: EvolutionSettings,
) -> EvolutionState:
    state = _new_state(case, settings)  # fresh objects of the right shapes, then overwritten
    state.generation = int(meta["generation"])
    state.run_counter = int(meta["run_counter"])
    state.logbook = [dict(r) for r in meta["logbook"]]
    state.ga_random.setstate(_random_state_from_json(meta["python_random_state"]))
    state.models_rng.bit_generator.state = meta["numpy_state"]
    state.model_based_index = int(meta.get("model_based_index", -1))
    state.model_based_info = dict(meta.get("model_based_info", {}))
    genes = np.asarray(arrays["genes"], dtype=np.float64)
    if genes.shape != state.genes.shape:
        raise SwarmkitError(
            f"checkpoint {path}: population genes have shape {genes.shape}, expected {state.genes.shape}"
        )
    state.genes = genes.copy()
    state.fitness = np.asarray(arrays["fitness"], dtype=np.float64).copy()
    if "model_based_policy" in arrays:
        state.model_based_policy = np.asarray(arrays["model_based_policy"], dtype=np.float64).copy()
    if state.models is not None:
        state.models.load_state(meta["hybrid"], arrays)
    return state


def _record(state: EvolutionState, wall: float, mb_fitness: float | None) -> None:
    s = state.settings
    f = state.fitness
    state.logbook.append(
        {
            "variant": s.variant,
            "seed": s.rep,
            "generation": state.generation,
            "mean": float(f.mean()),
            "std": float(f.std()),
            "max": float(f.max()),
            "min": float(f.min()),
            "root_seed": s.root_seed,
            "rep": s.rep,
            "simulations": state.run_counter,
            "model_based_fitness": float("nan") if mb_fitness is None else float(mb_fitness),
            "wall_s": float(wall),
        }
    )


def step(state: EvolutionState, sim: Simulator) -> None:
    """Advance ``state`` by one generation: offspring, their evaluation, and for the hybrid the models'
    update and the model-based individual in place of the worst offspring."""
    s = state.settings
    t0 = time.perf_counter()
    hybrid = state.models is not None
    offspring = vary(state.genes, state.fitness, state.ga_random)
    ev = sim.evaluate(offspring, state.run_counter, models=hybrid)
    state.run_counter += offspring.shape[0] * s.reruns
    state.genes = offspring
    state.fitness = ev.fitness
    state.generation += 1
    mb_fitness = None
    if hybrid:
        assert state.models is not None
        state.models.add(ev, state.models_rng)
        policy, info = state.models.policy(state.models_rng)
        genome = policy.reshape(1, -1)
        mb = sim.evaluate(genome, state.run_counter, models=True)
        state.run_counter += s.reruns
        state.models.add(mb, state.models_rng)
        worst = int(np.argmin(state.fitness))
        info["replaced_fitness"] = float(state.fitness[worst])
        state.genes[worst] = genome[0]
        state.model_based_policy = policy
        state.fitness[worst] = mb.fitness[0]
        state.model_based_index = worst
        mb_fitness = float(mb.fitness[0])
        state.model_based_info = {**info, "generation": state.generation, "fitness": mb_fitness}
    _record(state, time.perf_counter() - t0, mb_fitness)


def evolve(
    case: CaseStudy,
    settings: EvolutionSettings,
    *,
    checkpoint: str | os.PathLike[str] | None = None,
    resume: bool = False,
    progress: bool = True,
    on_generation: Callable[[EvolutionState], None] | None = None,
) -> EvolutionResult:
    """Run (or, with ``resume``, continue) an evolution up to ``settings.generations`` generations.

    With ``checkpoint``, the state is written there after every generation (and after the initial
    evaluation); with ``resume`` the evolution continues from that file, whose settings must equal
    ``settings`` except ``generations`` (so an evolution can be extended, as the original's were).
    ``on_generation`` is called with the state after each generation (tests, monitoring).
    """
    settings.validate()
    sim = Simulator(case, settings)
    ckpt = Path(checkpoint) if checkpoint is not None else None
    if resume:
        if ckpt is None:
            raise SwarmkitError("resume needs a checkpoint file (--checkpoint FILE)")
        meta, arrays = read_checkpoint(ckpt)
        _check_resumable(ckpt, meta, case, settings)
        state = _restore_state(ckpt, meta, arrays, case, settings)
        state.settings = settings
    else:
        state = _new_state(case, settings)
        ev = sim.evaluate(state.genes, 0, models=state.models is not None)
        state.run_counter = state.genes.shape[0] * settings.reruns
        state.fitness = ev.fitness
        if state.models is not None:
            state.models.add(ev, state.models_rng)
        if ckpt is not None:
            save_checkpoint(ckpt, state)

    bar = None
    todo = max(0, settings.generations - state.generation)
    if progress and todo:
        from tqdm.auto import tqdm

        bar = tqdm(
            total=settings.generations,
            initial=state.generation,
            desc=f"evolve {case.name} {settings.variant}",
            unit="gen",
        )
    while state.generation < settings.generations:
        step(state, sim)
        if ckpt is not None:
            save_checkpoint(ckpt, state)
        if on_generation is not None:
            on_generation(state)
        if bar is not None:
            bar.update(1)
            bar.set_postfix(mean=f"{state.logbook[-1]['mean']:.3f}", max=f"{state.logbook[-1]['max']:.3f}")
    if bar is not None:
        bar.close()
    best = int(np.argmax(state.fitness))
    n, m = case.n_states, case.n_actions
    return EvolutionResult(
        logbook=_logbook_frame(state.logbook),
        best_policy=decode_genome(state.genes[best], n, m),
        best_fitness=float(state.fitness[best]),
        best_index=best,
        state=state,
    )


# ---------------------------------------------------------------------------------------------- outputs
def write_logbook(path: str | os.PathLike[str], logbook: pd.DataFrame) -> Path:
    """Write the logbook CSV atomically (columns :data:`LOGBOOK_COLUMNS` first)."""
    missing = [c for c in LOGBOOK_COLUMNS if c not in logbook.columns]
    if missing:
        raise SwarmkitError(f"logbook lacks column(s) {', '.join(missing)}")
    cols = [*LOGBOOK_COLUMNS, *[c for c in logbook.columns if c not in LOGBOOK_COLUMNS]]
    with atomic_path(path) as tmp:
        logbook[cols].to_csv(tmp, index=False, float_format="%.17g")
    return Path(path)


def write_best_policy(path: str | os.PathLike[str], case: CaseStudy, result: EvolutionResult) -> Path:
    """The final generation's best individual as a policy file, with where it came from."""
    from swarmkit.policy import Policy, write_policy

    s = result.state.settings
    meta = {
        "source": f"evolution ({s.variant})",
        "variant": s.variant,
        "root_seed": s.root_seed,
        "rep": s.rep,
        "generation": result.state.generation,
        "population": s.population,
        "reruns": s.reruns,
        "robots": list(s.robots),
        "duration": float(s.duration if s.duration is not None else case.duration),
        "arena": s.arena,
        "fitness": result.best_fitness,
        "model_based": bool(result.best_index == result.state.model_based_index),
    }
    write_policy(path, Policy(case.name, result.best_policy, meta))
    return Path(path)


__all__ = [
    "EvolutionResult",
    "EvolutionSettings",
    "EvolutionState",
    "HybridModels",
    "LOGBOOK_COLUMNS",
    "Simulator",
    "VARIANTS",
    "evolve",
    "evolve_files",
    "initial_genes",
    "parse_robots",
    "read_checkpoint",
    "run_samples",
    "save_checkpoint",
    "step",
    "vary",
    "write_best_policy",
    "write_logbook",
]


def evolve_files(
    case: CaseStudy,
    settings: EvolutionSettings,
    *,
    out_logbook: str | os.PathLike[str],
    out_policy: str | os.PathLike[str],
    checkpoint: str | os.PathLike[str] | None = None,
    resume: bool = False,
    progress: bool = True,
) -> EvolutionResult:
    """The ``swarmkit evolve`` step: run (or resume) an evolution, then write its logbook and best policy.

    Both outputs are written atomically, and only once the last generation is done (the checkpoint is what
    survives an interruption).
    """
    for name, path in (("--out-logbook", out_logbook), ("--out-policy", out_policy)):
        if Path(path).is_dir():
            raise SwarmkitError(f"{name} {path} is a folder; expected a file path")
    result = evolve(case, settings, checkpoint=checkpoint, resume=resume, progress=progress)
    write_logbook(out_logbook, result.logbook)
    write_best_policy(out_policy, case, result)
    return result
