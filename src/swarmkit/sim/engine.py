"""The batched simulation engine: many independent runs of one case advanced in lock-step at 20 Hz.

Why batched: the paper's pipeline needs thousands of short runs (500 training runs per case, 100-run
benchmarks, evolution with 500 runs per generation). One compiled call advances all runs of a batch
(``numba.prange`` over runs), so Python overhead is paid once per chunk, not once per robot-step. State lives
in padded struct-of-arrays (:mod:`swarmkit.sim.kernels` documents the layout) so that callers can log, learn
online or evolve between chunks (:meth:`Batch.advance`, :meth:`Batch.set_policy`).

Faithful to the original simulator as docs/design.md describes it ("The original simulator, and what we
keep"), with its fixes (each a row of docs/fidelity.md):

- synchronous (Jacobi) update of all robots instead of the original's one-thread-per-robot asynchrony;
- case A's state is ``min(neighbours, 7)`` (the original aborted on 8+; :attr:`Batch.n_clamped` counts the
  decisions where the clamp fired) and timer phases are random (``random_timer_phase = 0`` restores the
  original's phase lock);
- B1/B2 use a symmetric +-45 deg front sector (``front_dropout`` mimics the original's bug);
- C's ``explore`` starts as Bernoulli(``explore_initial_prob``) per robot;
- a robot's first decision only sets its previous state: it is not counted as a transition from state 0;
- exact floating-point wall intersection (:mod:`swarmkit.sim.geometry`).

Determinism: a run's result depends only on its :class:`RunSpec` (policy, arena, seed, swarm size) and the
case, never on the batch it is in, its position there, the number of threads or how :meth:`Batch.advance`
is chunked. Spawn positions, headings and C's initial food come from the run's ``spawn`` stream (numpy, on the
Python side); every in-run draw comes from an xoshiro256** generator seeded from its ``engine`` stream.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numba
import numpy as np

from swarmkit.errors import SwarmkitError
from swarmkit.sim import kernels as K
from swarmkit.sim.case import CaseStudy
from swarmkit.sim.compose import kernel
from swarmkit.sim.controller import function_name
from swarmkit.sim.lanes import engine_name, groups
from swarmkit.sim.layout import STEPS_PER_SECOND, allocate, named_field, validate_policy_for_engine

__all__ = ["STEPS_PER_SECOND", "Batch", "BatchResult", "RunSpec", "validate_policy_for_engine"]


@dataclass(frozen=True)
class RunSpec:
    """One run: swarm size, policy, arena and seed sequence (streams ``spawn`` and ``engine`` are used).

    ``arena`` is a :class:`swarmkit.sim.arenas.Arena` (anything with ``walls``, ``spawn_box``, ``reach`` and
    ``sample_points(rng, n)``).
    """

    n_robots: int
    policy: np.ndarray
    arena: Any
    seed: np.random.SeedSequence


@dataclass
class BatchResult:
    """Everything a batch produced; see ``docs/architecture.md`` (Engine) for the fields' meaning.

    ``n_clamped`` (case A: decisions at which the neighbour count exceeded the last state) is an addition
    to the architecture's field list.
    """

    case: str
    duration: float
    n_robots: np.ndarray
    fitness: np.ndarray
    log_time: np.ndarray
    log_fitness: np.ndarray
    log_x: np.ndarray
    log_y: np.ndarray
    log_heading: np.ndarray
    log_state: np.ndarray
    counts: np.ndarray
    n_decisions: np.ndarray
    n_clamped: np.ndarray | None = None


def check_run_time(case: CaseStudy, stats: np.ndarray, fitness: np.ndarray) -> None:
    """A SwarmkitError naming the case's compiled function when a run went wrong at run time: a decision
    with a state or an action outside the case's (``stats[:, S_BAD]``, counted by
    :func:`swarmkit.sim.kernels.transition`) or an F_g that is not a finite number. Called by both engines
    after every step call, so a faulty controller stops the job before any table is written."""
    bad = stats[:, K.S_BAD]
    if bad.any():
        r = int(np.flatnonzero(bad)[0])
        control = case.controller.control if case.controller is not None else None
        raise SwarmkitError(
            f"case {case.name}: the controller's control function ({function_name(control)}) gave "
            f"{int(bad.sum())} decision(s) a state outside 0..{case.n_states - 1} or an action outside "
            f"0..{case.n_actions} (first in run {r}); its states must index state_labels and its actions "
            "action_labels (the environment is n_actions). NUMBA_BOUNDSCHECK=1 finds an index out of range "
            "inside it."
        )
    motion = stats[:, K.S_MOTION]
    if motion.any():
        from swarmkit.sim.codegen import PART_CODES

        r = int(np.flatnonzero(motion)[0])
        part = {v: k for k, v in PART_CODES.items()}.get(int(motion[r]), "?")
        fn = (case.controller.parts if case.controller is not None else {}).get(part)
        raise SwarmkitError(
            f"case {case.name}: the behaviour's {part} ({function_name(fn)}) returned a motion that is not a "
            f"finite number (first in run {r}); a motion primitive takes finite speeds [m/s] and yaw rates "
            "[rad/s]"
        )
    finite = np.isfinite(fitness)
    if not finite.all():
        where = np.argwhere(~finite)[0]
        fn = case.fitness.function if case.fitness is not None else None
        raise SwarmkitError(
            f"case {case.name}: the fitness function ({function_name(fn)}) returned "
            f"{float(fitness[tuple(where)])} (run {int(where[0])}); F_g must be a finite number"
        )


class Batch:
    """Many independent runs of one case advanced in lock-step at 20 Hz (prange over runs).

    ``advance(n)`` runs ``n`` more steps of every run; ``set_policy`` changes a run's policy between chunks
    (it takes effect at that run's next decisions). Logs are kept every 10 steps from step 10 (t = 0.5 s).

    The policy is kept per robot, ``(n_runs, max_robots, n_states, n_actions)``: :meth:`set_policy` gives
    every robot of a run the same one, :meth:`set_robot_policies` one each (online learning, where every
    robot optimises its own). ``robot_counts=True`` also counts each robot's transitions separately
    (:meth:`robot_counts`); it changes nothing else (same draws, same results).

    ``log=False`` keeps no per-robot log (the fitness-only mode: evolution and benchmarks read final values
    only); ``fitness_log=True`` then still records F_g(t) at the log times, and ``state_hist=True`` (implies
    ``fitness_log``) the number of robots in each state at the log times (:meth:`state_histogram`: Model 1's
    samples without the robot log). None of these changes a run's result.
    ``trig_resync`` N (B, C) rotates the headings' cos and sin between exact recomputations every N steps
    (:func:`swarmkit.sim.kernels.rotate`): faster, not bit-identical to the exact path (same statistics;
    tests/test_sim_fitness.py), still deterministic and independent of chunking and threads. None, the
    engine's behaviour without the option (datasets, benchmarks, online learning), is the exact path, which
    the kernel's slot encodes as 1 (N = 1 is the same path). Not a number of its own: the one default of the
    setting is the evolutions' (``EvolutionSettings.trig_resync``, ``evolution.trig_resync``). The range is
    checked here too, because the compiled kernel divides by it whoever the caller.
    """

    def __init__(
        self,
        case: CaseStudy,
        runs: Sequence[RunSpec],
        duration: float,
        *,
        log: bool = True,
        robot_counts: bool = False,
        fitness_log: bool = False,
        state_hist: bool = False,
        trig_resync: int | None = None,
        engine: str | None = None,
    ):
        lay = allocate(
            case, runs, duration, log=log, robot_counts=robot_counts, fitness_log=fitness_log,
            state_hist=state_hist,
        )  # fmt: skip
        self.case = case
        self.duration = lay.duration
        self.n_steps = lay.n_steps
        self.step = 0
        self.controller = lay.controller
        self._kernel = lay.kernel
        self._params = lay.params
        self._resync = 1  # the exact path (module docstring of swarmkit.sim.kernels, rotate)
        if trig_resync is not None:
            if (
                isinstance(trig_resync, bool)
                or not isinstance(trig_resync, int | np.integer)
                or trig_resync < 1
            ):
                raise SwarmkitError(f"trig_resync={trig_resync!r} must be a whole number of steps >= 1")
            self._resync = int(trig_resync)
        self._log = bool(log)
        self._fitness_log = bool(log or fitness_log or state_hist)
        self._state_hist = bool(state_hist)
        self._robot_counts = bool(robot_counts)
        self.n_runs = len(lay.n)
        self._n = lay.n
        self.max_robots = int(lay.n.max())
        self._n_items = lay.n_items
        self._n_samples = lay.n_samples
        self.arrays = lay.arrays
        self.engine = engine_name(engine)
        if self.engine == "lanes":
            self._lanes = kernel(lay.controller, case.fitness, lanes=True)
            self._groups = groups(self._n)

    # --- stepping ---------------------------------------------------------------------------------------
    @property
    def done(self) -> bool:
        """Whether all ``n_steps`` steps have been run."""
        return self.step >= self.n_steps

    def advance(self, n_steps: int | None = None) -> None:
        """Run ``n_steps`` more steps of every run (``None``: to the end; never past the end)."""
        remaining = self.n_steps - self.step
        if n_steps is None:
            n = remaining
        else:
            if isinstance(n_steps, bool) or not isinstance(n_steps, int | np.integer) or n_steps < 0:
                raise SwarmkitError(f"advance(n_steps={n_steps!r}): expected a whole number >= 0 or None")
            n = min(int(n_steps), remaining)
        if n <= 0:
            return
        # Dynamic scheduling, one run per chunk: runs differ in swarm size (cost ~ n^2), so numba's default
        # static split of the run range would leave one thread idle while the other finishes big runs.
        previous = numba.set_parallel_chunksize(1)
        try:
            self._advance(n)
        finally:
            numba.set_parallel_chunksize(previous)
        self.step += n
        check_run_time(self.case, self.arrays.stats, self.arrays.lf[:, : self._done_samples()])

    def _advance(self, n: int) -> None:
        if self.engine == "lanes":
            self._lanes.advance_lanes(
                n, self.step, self._resync, self._params, self.arrays, self._fitness_log, *self._groups
            )
            return
        self._kernel.advance_batch(
            n, self.step, self._resync, self._params, self._n, self.arrays, self._fitness_log
        )

    def set_policy(self, run: int, policy: np.ndarray) -> None:
        """Replace run ``run``'s policy (every robot's); it takes effect at that run's next decisions."""
        self._check_run(run)
        self.arrays.policy[run, :] = validate_policy_for_engine(self.case, policy, f"run {run}")

    def set_robot_policies(self, run: int, policies: np.ndarray) -> None:
        """Give each robot of run ``run`` its own policy, ``policies`` (n_robots, n_states, n_actions)."""
        self._check_run(run)
        n = int(self._n[run])
        arr = np.asarray(policies, dtype=np.float64)
        if arr.ndim != 3 or arr.shape[0] != n:
            raise SwarmkitError(
                f"run {run}: robot policies have shape {arr.shape}, expected ({n}, "
                f"{self.case.n_states}, {self.case.n_actions})"
            )
        checked = [
            validate_policy_for_engine(self.case, p, f"run {run} robot {i}") for i, p in enumerate(arr)
        ]
        self.arrays.policy[run, :n] = checked

    def robot_policies(self, run: int) -> np.ndarray:
        """Copy of each robot's policy in run ``run``, (n_robots, n_states, n_actions)."""
        self._check_run(run)
        return self.arrays.policy[run, : int(self._n[run])].copy()

    def _check_run(self, run: int) -> None:
        if isinstance(run, bool) or not isinstance(run, int | np.integer) or not 0 <= run < self.n_runs:
            raise SwarmkitError(f"run={run!r}: expected a run index in 0..{self.n_runs - 1}")

    # --- reading ----------------------------------------------------------------------------------------
    def counts(self) -> np.ndarray:
        """Transition counts so far, int64 (n_runs, n_actions + 1, n_states, n_states), C[from, to]."""
        return self.arrays.counts.copy()

    def robot_counts(self) -> np.ndarray:
        """Per-robot transition counts, int64 (n_runs, max_robots, n_actions + 1, n_states, n_states); rows
        of robots beyond a run's swarm size stay 0. Needs ``Batch(..., robot_counts=True)``."""
        if not self._robot_counts:
            raise SwarmkitError("per-robot counts are off: create the Batch with robot_counts=True")
        return self.arrays.rcounts.copy()

    def fitness(self) -> np.ndarray:
        """F_g of every run now (the case's fitness)."""
        out = np.zeros(self.n_runs)
        self._kernel.batch_fitness(self._params, self._n, self.arrays, out)
        check_run_time(self.case, self.arrays.stats, out)
        return out

    @property
    def n_robots(self) -> np.ndarray:
        """Swarm size of every run."""
        return self._n.copy()

    @property
    def n_decisions(self) -> np.ndarray:
        """Decisions taken so far per run (each robot's first one included)."""
        return self.arrays.stats[:, K.S_NDEC].copy()

    def counter(self, name: str) -> np.ndarray:
        """Per run: the controller's run counter ``name`` (one of ``controller.counters``)."""
        if name not in self.controller.counters:
            raise SwarmkitError(
                f"controller {self.controller.name} keeps no counter {name!r}; it keeps "
                f"{', '.join(self.controller.counters) or 'none'}"
            )
        return self.arrays.stats[:, K.S_FREE + self.controller.counters.index(name)].copy()

    def field(self, name: str) -> np.ndarray:
        """A behaviour's per-robot field ``name`` (its own, or the engine's ``timer``, ``action``,
        ``held0``/``held1``), a writable view (n_runs, max_robots), for tests and tools that set a scene."""
        return named_field(self.controller, self.arrays, name)

    @property
    def n_clamped(self) -> np.ndarray:
        """Per run: decisions at which a robot's state was clamped to the last one (the aggregation
        controller's ``clamped`` counter; 0 for controllers without it)."""
        if "clamped" not in self.controller.counters:
            return np.zeros(self.n_runs, np.int64)
        return self.counter("clamped")

    def snapshot(self, run: int) -> dict[str, Any]:
        """The current scene of one run, for animation: robots' x, y, heading (wrapped), state, and for
        foraging the food positions and the nest level (absolute, and its change)."""
        self._check_run(run)
        n = int(self._n[run])
        F = self.arrays.F[run]
        psi = F[K.F_PSI, :n]
        snap: dict[str, Any] = {
            "step": self.step,
            "time": self.step / STEPS_PER_SECOND,
            "x": F[K.F_X, :n].copy(),
            "y": F[K.F_Y, :n].copy(),
            "heading": np.angle(np.exp(1j * psi)),
            "state": self.arrays.I[run, K.I_ST, :n].copy(),
        }
        if self._n_items:
            snap["food"] = self.arrays.items[run, :, : self._n_items].T.copy()
        if self.controller.describe is not None:
            A = self.arrays
            snap.update(self.controller.describe(A.F[run], A.I[run], A.RS[run], self._params, n))
        return snap

    def _done_samples(self) -> int:
        return min(self.step // K.LOG_EVERY, self._n_samples)

    def fitness_log(self) -> tuple[np.ndarray, np.ndarray] | None:
        """(log times, F_g at those times per run) so far, or None when the batch records no F_g(t)."""
        if not self._fitness_log:
            return None
        done = self._done_samples()
        return self._log_time(done), self.arrays.lf[:, :done].copy()

    @property
    def has_state_hist(self) -> bool:
        """Whether the batch records the per-sample state histogram (``state_hist=True``)."""
        return self._state_hist

    def state_histogram(self) -> np.ndarray:
        """Robots per state at each log time so far, int32 (n_runs, samples, n_states); robots without a
        state yet are not counted. Needs ``Batch(..., state_hist=True)``."""
        if not self._state_hist:
            raise SwarmkitError("the state histogram is off: create the Batch with state_hist=True")
        return self.arrays.hist[:, : self._done_samples()].copy()

    @staticmethod
    def _log_time(done: int) -> np.ndarray:
        return (np.arange(1, done + 1) * (K.LOG_EVERY / STEPS_PER_SECOND)).astype(np.float64)

    def result(self) -> BatchResult:
        """The batch's results so far (log samples up to the current step; robot logs empty if
        ``log=False``)."""
        done = self._done_samples()
        return BatchResult(
            case=self.case.name,
            duration=self.step / STEPS_PER_SECOND if not self.done else self.duration,
            n_robots=self._n.copy(),
            fitness=self.fitness(),
            log_time=self._log_time(done),
            log_fitness=self.arrays.lf[:, :done].copy(),
            log_x=self.arrays.lx[:, :done].copy(),
            log_y=self.arrays.ly[:, :done].copy(),
            log_heading=self.arrays.lh[:, :done].copy(),
            log_state=self.arrays.ls[:, :done].copy(),
            counts=self.counts(),
            n_decisions=self.n_decisions,
            n_clamped=self.n_clamped,
        )


def simulate(case: CaseStudy, runs: Sequence[RunSpec], duration: float, *, log: bool = True) -> BatchResult:
    """Run a whole batch to the end and return its results."""
    batch = Batch(case, runs, duration, log=log)
    batch.advance()
    return batch.result()
