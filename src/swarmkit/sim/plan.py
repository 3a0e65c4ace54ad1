"""One run planner: the seeding contract turned into the engine's RunSpecs.

Datasets (:func:`swarmkit.data.dataset.plan_runs`), benchmarks
(:func:`swarmkit.evaluate.benchmark.benchmark_policies`,
:func:`swarmkit.evaluate.benchmark.random_policies`) and evolutions
(:meth:`swarmkit.evolution.evaluation.Simulator.specs`) all plan runs the same way: run ``j`` of a dataset
name draws everything from
``run_seed(root_seed, case, dataset, j)``'s named streams (:data:`swarmkit.seeding.STREAMS`):

- ``swarm_size``: the swarm size, uniform in ``robots = (lo, hi)`` inclusive (a fixed size is ``(n, n)``);
- ``policy``: a random policy of the case, when the caller gives none;
- ``arena``: the arena, for ``random`` (a fixed arena is built once and shared: it is immutable);
- ``spawn`` and ``engine``: drawn by the engine itself from the RunSpec's seed.

The streams are independent, so the order of these draws, or a draw a caller does not need, never changes
another one: a run's spec is a function of ``(root_seed, case, dataset, j)`` and the caller's choices only.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable
from typing import Any

import numpy as np

from swarmkit import seeding
from swarmkit.errors import SwarmkitError

#: Runs simulated per engine call: bounds the memory of the padded (runs x samples x robots) log arrays while
#: keeping both cores busy.
BATCH_RUNS = 64

#: A policy for every run: one (N, M) array for all, a function of the run index, or None (random per run).
PolicyChoice = np.ndarray | Callable[[int], np.ndarray] | None


def parse_robots(text: str) -> tuple[int, int]:
    """``"1-30"`` -> (1, 30); ``"30"`` -> (30, 30). A SwarmkitError for anything else (ranges are checked
    by the caller, which knows its limits)."""
    m = re.fullmatch(r"\s*(-?\d+)\s*(?:-\s*(-?\d+)\s*)?", str(text))
    if not m:
        raise SwarmkitError(f"--robots {text!r}: expected a swarm size N or a range LO-HI (e.g. 1-30)")
    lo = int(m.group(1))
    hi = int(m.group(2)) if m.group(2) is not None else lo
    return lo, hi


class ArenaSource:
    """Arenas per run: a fresh seeded one for ``"random"``, otherwise one shared (immutable) arena."""

    def __init__(self, spec: str) -> None:
        self.spec = str(spec)
        self._fixed: Any = None

    def get(self, make_rng: Callable[[], np.random.Generator]) -> Any:
        """A run's arena: drawn from ``make_rng()`` (its ``arena`` stream) for ``random``, else the shared
        one. A function, not a generator, so that the runs of a fixed arena, which draw nothing, build
        none."""
        from swarmkit.sim.arenas import make_arena

        if self.spec == "random":
            return make_arena(self.spec, make_rng())
        if self._fixed is None:
            self._fixed = make_arena(self.spec, make_rng())
        return self._fixed


def random_policy(case: Any, root_seed: int, dataset: str, run_index: int) -> np.ndarray:
    """The random policy of run ``run_index`` of a dataset (its ``policy`` stream)."""
    seq = seeding.run_seed(root_seed, case.name, dataset, run_index)
    return case.random_policy(seeding.rng(seeding.stream(seq, "policy")))


def plan(
    case: Any,
    *,
    root_seed: int,
    dataset: str,
    run_ids: Iterable[int],
    robots: tuple[int, int],
    arenas: ArenaSource | str,
    policy: PolicyChoice = None,
) -> list[Any]:
    """The RunSpecs (:class:`swarmkit.sim.engine.RunSpec`) of runs ``run_ids`` of a dataset of ``case``.

    Args:
        root_seed, dataset: with the case and the run index, the run's seed (the seeding contract).
        robots: swarm sizes ``(lo, hi)``, inclusive, one drawn per run (``(n, n)``: always n).
        arenas: an :class:`ArenaSource` (share it across calls to build a fixed arena once) or a spec.
        policy: one policy for every run, ``policy(j)`` for run j, or None: run j's random policy.
    """
    from swarmkit.sim.engine import RunSpec

    source = arenas if isinstance(arenas, ArenaSource) else ArenaSource(arenas)
    lo, hi = int(robots[0]), int(robots[1])
    specs = []
    for j in run_ids:
        # only the streams this run needs (seeding.stream: no spawn, so the engine gets the same sequence)
        seq = seeding.run_seed(root_seed, case.name, dataset, j)
        n = int(seeding.rng(seeding.stream(seq, "swarm_size")).integers(lo, hi + 1))
        if policy is None:
            pol = case.random_policy(seeding.rng(seeding.stream(seq, "policy")))
        elif callable(policy):
            pol = policy(int(j))
        else:
            pol = policy
        world = source.get(lambda seq=seq: seeding.rng(seeding.stream(seq, "arena")))
        specs.append(RunSpec(n_robots=n, policy=pol, arena=world, seed=seq))
    return specs


__all__ = ["BATCH_RUNS", "ArenaSource", "PolicyChoice", "parse_robots", "plan", "random_policy"]
