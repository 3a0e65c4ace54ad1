"""One run layout for both engines: every run's arrays, allocated, validated, spawned and initialised.

Why one module: the numba engine (:class:`swarmkit.sim.engine.Batch`, all runs of a batch) and the pymunk
engine (:class:`swarmkit.sim.rigid.RigidRun`, one run) run the same compiled controllers over the same arrays
(:class:`swarmkit.sim.kernels.Arrays`), so both start from :func:`allocate`: the checks of the case, the runs
and the duration, the spawn from each run's ``spawn`` stream, the wall grids, and the controllers' ``init``.
Nothing outside this module and the kernels knows the arrays' shapes; a behaviour's author never does
(:mod:`swarmkit.sim.codegen` maps its named fields to rows).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from swarmkit.errors import SwarmkitError
from swarmkit.seeding import engine_state, rng, stream
from swarmkit.sim import kernels as K
from swarmkit.sim.case import CaseStudy, require_simulable
from swarmkit.sim.compose import kernel
from swarmkit.sim.wallgrid import wall_grid

STEPS_PER_SECOND = 20


@dataclass
class RunLayout:
    """What :func:`allocate` gives an engine: the case's compiled controller and kernel, its packed
    parameters, the arrays, each run's swarm size, the duration and its steps, the items per run and the
    log samples the arrays hold."""

    case: CaseStudy
    controller: Any
    kernel: Any
    params: np.ndarray
    arrays: K.Arrays
    n: np.ndarray
    duration: float
    n_steps: int
    n_items: int
    n_samples: int


def validate_policy_for_engine(case: CaseStudy, policy: Any, where: str) -> np.ndarray:
    """The policy as float64 (n_states, n_actions), or a SwarmkitError naming ``where`` and the problem."""
    arr = np.asarray(policy, dtype=np.float64)
    if arr.shape != case.policy_shape:
        raise SwarmkitError(
            f"{where}: policy has shape {arr.shape}, expected {case.policy_shape} for case {case.name}"
        )
    if not np.all(np.isfinite(arr)):
        raise SwarmkitError(f"{where}: policy has non-finite entries")
    if np.any(arr < 0):
        raise SwarmkitError(f"{where}: policy has negative entries (min {arr.min():g})")
    if case.policy_kind == "categorical":
        sums = arr.sum(axis=1)
        bad = np.flatnonzero(np.abs(sums - 1.0) > 1e-6)
        if bad.size:
            s = int(bad[0])
            raise SwarmkitError(f"{where}: policy row {s} sums to {sums[s]:.9g}, expected 1 (within 1e-6)")
    elif np.any(arr > 1.0):
        raise SwarmkitError(f"{where}: policy has probabilities above 1 (max {arr.max():g})")
    return np.ascontiguousarray(arr)


def _arena_walls(arena: Any, where: str) -> np.ndarray:
    try:
        walls = np.asarray(arena.walls, dtype=np.float64)
    except (AttributeError, TypeError, ValueError):
        raise SwarmkitError(f"{where}: arena has no usable 'walls' array") from None
    if walls.size == 0:
        return np.zeros((0, 4))
    if walls.ndim != 2 or walls.shape[1] != 4:
        raise SwarmkitError(f"{where}: arena walls have shape {walls.shape}, expected (n_walls, 4)")
    if not np.all(np.isfinite(walls)):
        raise SwarmkitError(f"{where}: arena walls have non-finite coordinates")
    return walls


def _spawn_box(arena: Any, where: str) -> tuple[np.ndarray, float]:
    """The arena's spawn box and reach, checked (and that it can sample spawn points)."""
    try:
        box = np.asarray(arena.spawn_box, dtype=np.float64).reshape(4)
        reach = float(arena.reach)
    except (AttributeError, TypeError, ValueError):
        raise SwarmkitError(f"{where}: arena needs a spawn_box (4 numbers) and a reach") from None
    if not (np.all(np.isfinite(box)) and box[0] <= box[1] and box[2] <= box[3] and reach > 0):
        raise SwarmkitError(f"{where}: arena spawn_box={tuple(box)} / reach={reach} are not valid")
    if not callable(getattr(arena, "sample_points", None)):
        raise SwarmkitError(f"{where}: arena has no sample_points(rng, n) method (see swarmkit.sim.arenas)")
    return box, reach


def named_field(controller: Any, arrays: K.Arrays, name: str) -> np.ndarray:
    """The writable view (n_runs, max_robots) of a behaviour's field ``name`` (its own, or the engine's
    ``timer``, ``action``, ``held0``, ``held1``): the one place a name meets its row."""
    rows = controller.field_rows
    if name not in rows:
        raise SwarmkitError(
            f"controller {controller.name} has no field {name!r}; it has {', '.join(rows) or 'none'}"
        )
    kind, row = rows[name]
    return (arrays.F if kind == "F" else arrays.I)[:, row, :]


def allocate(
    case: CaseStudy,
    runs: Sequence[Any],
    duration: float,
    *,
    log: bool = True,
    robot_counts: bool = False,
    fitness_log: bool = False,
    state_hist: bool = False,
) -> RunLayout:
    """Every run's arrays, validated, spawned and at the controllers' start state (``init``), for
    ``duration`` seconds, with :class:`swarmkit.sim.engine.Batch`'s options (``log=False``: no robot log;
    ``fitness_log``/``state_hist``: F_g(t) and the state histogram without it; ``robot_counts``: per-robot
    transition counts). A bad case, run, arena or duration is a SwarmkitError naming the run."""
    controller = require_simulable(case).controller
    try:
        duration = float(duration)
    except (TypeError, ValueError):
        raise SwarmkitError(f"duration={duration!r} must be a number of seconds") from None
    if not (math.isfinite(duration) and duration > 0):
        raise SwarmkitError(f"duration={duration} must be a positive number of seconds")
    n_steps = int(round(duration * STEPS_PER_SECOND))
    if n_steps < 1:
        raise SwarmkitError(f"duration={duration} s is shorter than one step (0.05 s)")
    runs = list(runs)
    if not runs:
        raise SwarmkitError("a batch needs at least one run")

    compiled = kernel(controller, case.fitness)
    params = controller.pack(case.params, f"case {case.name}")
    fitness_log = bool(log or fitness_log or state_hist)

    n_runs = len(runs)
    n_arr = np.zeros(n_runs, np.int64)
    # An arena is immutable and most runs share one (an evolution's 500 runs, a dataset's shard), so its
    # walls, spawn box and reach are read and checked once per arena object, not per run.
    arena_of: dict[int, tuple[np.ndarray, np.ndarray, float]] = {}
    run_arenas = []
    for r, spec in enumerate(runs):
        where = f"run {r}"
        n = spec.n_robots
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
            raise SwarmkitError(f"{where}: n_robots={n!r} must be a whole number >= 1")
        n_arr[r] = n
        if id(spec.arena) not in arena_of:
            arena_of[id(spec.arena)] = (_arena_walls(spec.arena, where), *_spawn_box(spec.arena, where))
        run_arenas.append(arena_of[id(spec.arena)])
    max_n = int(n_arr.max())
    n_items = controller.n_items(params)
    ni_alloc = max(n_items, 1)

    F = np.zeros((n_runs, K.F_FREE + controller.float_fields, max_n))
    I = np.zeros((n_runs, K.I_FREE + controller.int_fields, max_n), np.int64)
    RS = np.zeros((n_runs, max(controller.run_scalars, 1)))
    stats = np.zeros((n_runs, K.S_FREE + len(controller.counters)), np.int64)
    counts = np.zeros((n_runs, case.n_actions + 1, case.n_states, case.n_states), np.int64)
    rngs = np.zeros((n_runs, 4), np.uint64)
    policy = np.zeros((n_runs, max_n, case.n_states, case.n_actions))
    # per-robot counts: 0 robots when off (the kernel then skips them; one compiled version serves both)
    n_rc = max_n if robot_counts else 0
    rcounts = np.zeros((n_runs, n_rc, case.n_actions + 1, case.n_states, case.n_states), np.int64)
    max_walls = max(1, max(len(a[0]) for a in run_arenas))
    walls_arr = np.zeros((n_runs, max_walls, 4))
    n_walls = np.zeros(n_runs, np.int64)
    sbox = np.zeros((n_runs, 4))
    reach_arr = np.zeros(n_runs)
    items = np.zeros((n_runs, 2, ni_alloc))  # x row, y row
    taken = np.zeros((n_runs, ni_alloc), np.int64)

    grids: dict[bytes, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
    run_grids = []
    last_policy: tuple[Any, np.ndarray] | None = None  # consecutive runs often share one policy object
    for r, spec in enumerate(runs):
        where = f"run {r}"
        if last_policy is None or last_policy[0] is not spec.policy:
            last_policy = (spec.policy, validate_policy_for_engine(case, spec.policy, where))
        policy[r, :] = last_policy[1]
        walls, sbox[r], reach_arr[r] = run_arenas[r]
        walls_arr[r, : len(walls)] = walls
        n_walls[r] = len(walls)
        key = walls.tobytes()
        if key not in grids:
            grids[key] = wall_grid(walls)
        run_grids.append(grids[key])
        if not isinstance(spec.seed, np.random.SeedSequence):
            raise SwarmkitError(f"{where}: seed must be a numpy SeedSequence (see swarmkit.seeding.run_seed)")
        spawn = rng(stream(spec.seed, "spawn"))
        n = int(n_arr[r])
        pts = np.asarray(spec.arena.sample_points(spawn, n), dtype=np.float64)
        if pts.shape != (n, 2):
            raise SwarmkitError(f"{where}: arena.sample_points returned shape {pts.shape}, expected ({n}, 2)")
        F[r, K.F_X, :n] = pts[:, 0]
        F[r, K.F_Y, :n] = pts[:, 1]
        F[r, K.F_PSI, :n] = spawn.uniform(-math.pi, math.pi, n)
        if n_items:
            placed = np.asarray(spec.arena.sample_points(spawn, n_items), dtype=np.float64)
            items[r, :, :n_items] = placed.T
        rngs[r] = engine_state(stream(spec.seed, "engine"))

    max_cells = max(len(g[1]) for g in run_grids)
    max_nnz = max(1, max(len(g[2]) for g in run_grids))
    gm = np.zeros((n_runs, K.NG))
    cptr = np.zeros((n_runs, max_cells), np.int32)
    cidx = np.zeros((n_runs, max_nnz), np.int32)
    for r, (meta, ptr, idx) in enumerate(run_grids):
        gm[r] = meta
        cptr[r, : len(ptr)] = ptr
        cidx[r, : len(idx)] = idx

    n_samples = n_steps // K.LOG_EVERY if fitness_log else 0
    shape = (n_runs, n_samples if log else 0, max_n)  # empty: the kernel skips the robot log
    arrays = K.Arrays(
        F=F,
        I=I,
        RS=RS,
        stats=stats,
        counts=counts,
        rng=rngs,
        policy=policy,
        walls=walls_arr,
        n_walls=n_walls,
        gm=gm,
        cptr=cptr,
        cidx=cidx,
        sbox=sbox,
        reach=reach_arr,
        items=items,
        taken=taken,
        lx=np.full(shape, np.nan, np.float32),
        ly=np.full(shape, np.nan, np.float32),
        lh=np.full(shape, np.nan, np.float32),
        ls=np.full(shape, -1, np.int8),
        lf=np.full((n_runs, n_samples), np.nan),
        rcounts=rcounts,
        hist=np.zeros((n_runs, n_samples if state_hist else 0, case.n_states), np.int32),
        n_items=n_items,
    )
    compiled.init_batch(params, n_arr, arrays)
    return RunLayout(case, controller, compiled, params, arrays, n_arr, duration, n_steps, n_items, n_samples)
