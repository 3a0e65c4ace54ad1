"""A second physics for the same controllers: rigid discs and static wall segments in pymunk.

The numba engine (:mod:`swarmkit.sim.engine`) is the original's world: point robots that can overlap, kept
apart only by the controllers' soft lattice repulsion, and a "kill" that freezes a robot whose next second
of motion would cross a wall (docs/fidelity.md, rows S1 and E1-E10). This engine keeps everything a robot
*decides* and replaces what the world *does*:

- the same controllers: every step runs the case's composed kernel (:mod:`swarmkit.sim.loop`,
  ``control_external``: the step loop the numba engine runs, with ``external=True``: sensing, decisions,
  timers, wall probes, the lattice term, C's nest and food) on the same run arrays
  (:class:`swarmkit.sim.kernels.Arrays` of a one-run :class:`swarmkit.sim.engine.Batch`), so a case's
  behaviour is written once;
- robots are rigid discs of radius :data:`ROBOT_RADIUS` (0.2 m: the disc the original draws for a robot,
  ``scale`` in its ``conf/parameters.xml``; its physics never used a body), walls static segments;
  contacts (robot-robot and robot-wall) are solved by pymunk (Chipmunk2D) instead of being allowed
  (overlaps) or pre-empted (the kill);
- top-down velocity control with a bounded force: each step a robot's velocity is driven towards its
  commanded velocity u with the original's first-order law a = 2 (u - v) [1/s], |a| <= :data:`A_MAX`
  (the force is m a on a 1 kg disc), then pymunk integrates and resolves contacts. Free motion therefore
  tracks the numba engine's kinematics (the same 0.5 s lag and skid of oriented robots), and a robot pushing
  against a wall or a neighbour pushes with at most m * A_MAX; the command is held for the 0.05 s control
  step, which pymunk integrates in :data:`SUBSTEPS` substeps;
- the heading is the controllers' state, integrated psi += omega dt as in the original (there are no yaw
  dynamics there either); discs have infinite moment of inertia, so contacts never turn a robot;
- a wall contact (a disc within :data:`CONTACT_TOL` of a wall after the step) sets the robot's ``moving``
  flag to false, the role the kill played for the transition counts (a move that hit a wall is attributed to
  the environment at the next decision).

Why this control scheme rather than a kinematic control body with pivot/gear joints (pymunk's
"tank" example): the joint scheme makes a body follow its control body with no lag (up to the joint's
max force), which would change every controller's free-motion response; the original's controllers were
designed with, and learned on, the 0.5 s velocity lag. Driving the velocity by a bounded force reproduces
that lag exactly and still lets the physics decide every contact; it also needs one body per robot instead
of two bodies and two constraints. ``docs/fidelity.md`` (rows E1-E10) lists the differences.

Initial state: a run starts exactly as in the numba engine (same spawn positions and headings, same timer
phases, same food; the RunSpec's ``spawn`` and ``engine`` streams), except that a spawn point whose disc
would overlap a wall or an earlier robot's disc is redrawn (from a child of the ``spawn`` stream, so the
other draws do not move). Determinism: a run's result depends only on its RunSpec and the case; runs are
independent, so they are spread over processes (:func:`simulate`) with results independent of their number.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numba as nb
import numpy as np

from swarmkit.errors import SwarmkitError
from swarmkit.seeding import rng as make_rng
from swarmkit.seeding import stream
from swarmkit.sim import kernels as K
from swarmkit.sim.case import CaseStudy
from swarmkit.sim.engine import BatchResult, check_run_time
from swarmkit.sim.layout import STEPS_PER_SECOND, allocate, named_field

#: Disc radius of a robot [m] (the original draws a robot as a disc of radius ``scale`` = 0.2 m).
ROBOT_RADIUS = 0.2
#: Bound on the driving acceleration [m/s^2]: 2 (1/s) x the largest |u - v| of free motion (|u|, |v| below
#: the box clip's sqrt(2) m/s), so it binds only after a contact has pushed a robot faster than it commands.
A_MAX = K.VEL_GAIN * 2.0 * math.sqrt(2.0) * K.PARTICLE_CLIP
#: A disc whose centre is within ROBOT_RADIUS + CONTACT_TOL of a wall after a step is touching it [m].
CONTACT_TOL = 0.01
#: pymunk settings: allowed penetration before contacts push back [m], solver iterations per step, and
#: physics substeps per 0.05 s control step. Chipmunk moves bodies before it detects new contacts, so a
#: first contact overshoots by up to (closing speed x substep): 4 substeps keep it near 1 cm at 1 m/s.
COLLISION_SLOP = 0.001
ITERATIONS = 10
SUBSTEPS = 4
#: Batches of fewer robot-steps than this run in this process whatever ``processes`` says, unless the worker
#: pool is already running: starting worker processes (imports, compiled-kernel loading) costs more than
#: ~2 s of simulation. Results are the same either way.
IN_PROCESS_WORK = 3e6
#: The largest overlap (robot-robot or robot-wall) the tests accept [m].
OVERLAP_TOL = 0.02

_JIT = {"cache": True, "error_model": "numpy"}


# --- compiled helpers around the controllers ----------------------------------------------------------
@nb.njit(**_JIT)
def command_velocities(n, F, U, rec_of, vel, a_max):
    """Drive each robot's velocity towards its command (a = 2 (u - v), |a| <= a_max) into the pymunk
    velocity records ``vel[2 k : 2 k + 2]`` (record k = rec_of[i]), and integrate the heading."""
    for i in range(n):
        vx = F[K.F_VX, i]
        vy = F[K.F_VY, i]
        ax = K.VEL_GAIN * (U[0, i] - vx)
        ay = K.VEL_GAIN * (U[1, i] - vy)
        a = math.sqrt(ax * ax + ay * ay)
        if a > a_max:
            ax *= a_max / a
            ay *= a_max / a
        k = rec_of[i]
        vel[2 * k] = vx + ax * K.DT
        vel[2 * k + 1] = vy + ay * K.DT
        F[K.F_PSI, i] += U[2, i]


@nb.njit(**_JIT)
def wall_distance(x, y, walls, n_walls, a0, a1, cidx):
    """Distance from (x, y) to the nearest wall: the point's wall-grid cell list when it has one (every
    wall within 2.6 m of the cell), else all walls; inf when there are none within reach."""
    best = np.inf
    m = (a1 - a0) if a0 >= 0 else n_walls
    for k in range(m):
        w = cidx[a0 + k] if a0 >= 0 else k
        x0 = walls[w, 0]
        y0 = walls[w, 1]
        dx = walls[w, 2] - x0
        dy = walls[w, 3] - y0
        ll = dx * dx + dy * dy
        t = 0.0
        if ll > 0.0:
            t = ((x - x0) * dx + (y - y0) * dy) / ll
            t = min(max(t, 0.0), 1.0)
        ex = x - x0 - t * dx
        ey = y - y0 - t * dy
        d = math.sqrt(ex * ex + ey * ey)
        if d < best:
            best = d
    return best


@nb.njit(**_JIT)
def read_back(n, F, I, rec, rec_of, walls, n_walls, gm, cptr, cidx, touch):
    """Copy positions and velocities from the pymunk records (x, y, vx, vy per record) into ``F``; a robot
    touching a wall (centre within ``touch`` of one) has ``moving`` set to false. Returns the number of
    wall contacts."""
    hits = 0
    for i in range(n):
        k = rec_of[i]
        x = rec[4 * k]
        y = rec[4 * k + 1]
        F[K.F_X, i] = x
        F[K.F_Y, i] = y
        F[K.F_VX, i] = rec[4 * k + 2]
        F[K.F_VY, i] = rec[4 * k + 3]
        if n_walls > 0:
            a0, a1 = K.cell_range(x, y, gm, cptr)
            if a0 < 0 or a1 > a0:
                if wall_distance(x, y, walls, n_walls, a0, a1, cidx) <= touch:
                    I[K.I_MOVING, i] = 0
                    hits += 1
    return hits


@nb.njit(**_JIT)
def overlaps(x, y, n, radius, walls, n_walls):
    """(largest robot-robot overlap, largest robot-wall overlap) [m] of discs at (x, y); 0 when none."""
    worst_rr = 0.0
    for i in range(n):
        for j in range(i + 1, n):
            d = math.sqrt((x[i] - x[j]) ** 2 + (y[i] - y[j]) ** 2)
            worst_rr = max(worst_rr, 2.0 * radius - d)
    worst_rw = 0.0
    empty = np.zeros(0, np.int32)
    for i in range(n):
        if n_walls > 0:
            worst_rw = max(worst_rw, radius - wall_distance(x[i], y[i], walls, n_walls, -1, -1, empty))
    return worst_rr, worst_rw


# --- one run ----------------------------------------------------------------------------------------
def _resolve_spawn_overlaps(x: np.ndarray, y: np.ndarray, arena: Any, walls: np.ndarray, seq) -> int:
    """Redraw spawn points whose disc overlaps a wall or an earlier robot's disc (in place); returns how
    many were redrawn. Draws come from a child of the run's ``spawn`` stream, so nothing else moves."""
    n = len(x)
    fix = None
    moved = 0
    nw = len(walls)
    empty = np.zeros(0, np.int32)
    for i in range(n):
        for _ in range(100_000):
            clear = True
            if nw and wall_distance(x[i], y[i], walls, nw, -1, -1, empty) < ROBOT_RADIUS:
                clear = False
            if clear and i:
                d2 = (x[:i] - x[i]) ** 2 + (y[:i] - y[i]) ** 2
                clear = bool(d2.min() >= (2.0 * ROBOT_RADIUS) ** 2)
            if clear:
                break
            if fix is None:
                fix = make_rng(np.random.SeedSequence(seq.entropy, spawn_key=(*seq.spawn_key, 0)))
            p = np.asarray(arena.sample_points(fix, 1), dtype=np.float64)
            x[i], y[i] = p[0, 0], p[0, 1]
            moved += 1
        else:
            raise SwarmkitError(
                f"no room for robot {i} of {n}: its {ROBOT_RADIUS} m disc overlaps a wall or another robot "
                "after 100000 draws; expected an arena with room for the swarm"
            )
    return moved


class RigidRun:
    """One run of a case in pymunk: the numba engine's controllers, rigid-disc physics.

    ``advance(n)`` runs n more steps (None: to the end); ``positions()`` the robots' current (x, y);
    ``result()`` the arrays of one run of a :class:`swarmkit.sim.engine.BatchResult`. The controller state
    uses the layout of :mod:`swarmkit.sim.kernels` (``F``, ``I``, ``RS``), so tests can set a scene.
    """

    def __init__(self, case: CaseStudy, spec: Any, duration: float, *, log: bool = True):
        import pymunk
        import pymunk.batch as pb

        # The run layout validates the case, the RunSpec and the duration, spawns the robots and draws the
        # controllers' initial state from the run's streams, as for the numba engine: the pymunk run starts
        # from it.
        lay = allocate(case, [spec], duration, log=log)
        self.case = case
        self.n_steps = lay.n_steps
        self.duration = lay.duration
        self.step = 0
        self._log = bool(log)
        self._kernel = lay.kernel
        self._controller = lay.controller
        self._kernel_counters = lay.controller.counters
        self._params = lay.params
        self._A = A = lay.arrays
        self.arrays = A  # the run's arrays (run 0 of the layout): the controller state tests may set
        n = int(lay.n[0])
        self.n = n
        nw = int(A.n_walls[0])
        self._F = A.F[0]  # views of the batch's run 0: the controller state tests may set
        self._I = A.I[0]
        self._RS = A.RS[0]
        self._walls = np.ascontiguousarray(A.walls[0])
        self._n_walls = nw
        self._n_samples = A.lf.shape[1]
        self.spawn_redrawn = _resolve_spawn_overlaps(
            self._F[K.F_X, :n],
            self._F[K.F_Y, :n],
            spec.arena,
            self._walls[:nw],
            stream(spec.seed, "spawn"),
        )
        self._U = np.zeros((3, n))  # the controllers' commands of a step: ux, uy, dpsi per robot
        self._parent = np.empty(n, np.int64)
        self._order = np.arange(n)
        self.wall_contacts = 0

        space = pymunk.Space()
        space.iterations = ITERATIONS
        space.collision_slop = COLLISION_SLOP
        space.damping = 1.0
        for w in self._walls[:nw]:
            seg = pymunk.Segment(space.static_body, (w[0], w[1]), (w[2], w[3]), 0.0)
            seg.friction = 0.0
            seg.elasticity = 0.0
            space.add(seg)
        bodies = []
        for i in range(n):
            body = pymunk.Body(1.0, math.inf)
            body.position = (float(self._F[K.F_X, i]), float(self._F[K.F_Y, i]))
            disc = pymunk.Circle(body, ROBOT_RADIUS)
            disc.friction = 0.0
            disc.elasticity = 0.0
            space.add(body, disc)
            bodies.append(body)
        self._space = space
        self._bodies = bodies
        self._pb = pb
        self._fields_get = pb.BodyFields.BODY_ID | pb.BodyFields.POSITION | pb.BodyFields.VELOCITY
        self._fields_set = pb.BodyFields.VELOCITY
        buf = pb.Buffer()
        pb.get_space_bodies(space, self._fields_get, buf)
        ids = np.frombuffer(buf.int_buf(), dtype=np.int64).copy()
        where = {int(v): k for k, v in enumerate(ids)}
        try:
            self._rec_of = np.array([where[body.id] for body in bodies], dtype=np.int64)
        except KeyError:  # pragma: no cover - a pymunk whose batch API skips bodies
            raise SwarmkitError("pymunk's batch API did not list every robot body") from None
        self._n_rec = len(ids)
        self._rec = np.frombuffer(buf.float_buf(), dtype=np.float64).copy()
        self._get_buf = buf
        self._vel = np.zeros(2 * self._n_rec)
        for k in range(self._n_rec):  # records that are not robots keep their velocity
            self._vel[2 * k : 2 * k + 2] = self._rec[4 * k + 2 : 4 * k + 4]
        self._set_buf = pb.Buffer()
        self._set_buf.set_float_buf(self._vel)

    @property
    def done(self) -> bool:
        return self.step >= self.n_steps

    def advance(self, n_steps: int | None = None) -> None:
        """Run ``n_steps`` more steps (None: to the end; never past the end)."""
        remaining = self.n_steps - self.step
        todo = remaining if n_steps is None else min(int(n_steps), remaining)
        for _ in range(max(todo, 0)):
            stepno = self.step + 1
            self._control(stepno)
            self._move()
            self.step = stepno
            if self._log and stepno % K.LOG_EVERY == 0:
                smp = stepno // K.LOG_EVERY - 1
                if smp < self._n_samples:
                    self._kernel.log_sample(smp, self._params, self.n, self._A, 0, self._parent, self._order)
        check_run_time(self.case, self._A.stats, self._A.lf[:, : self._done_samples()])

    def _control(self, stepno: int) -> None:
        """Every robot's controller for step ``stepno`` (the numba engine's code): commands into ``_U``."""
        self._kernel.control_external(stepno, self._params, self.n, self._A, 0, self._U)

    def _move(self) -> None:
        """One 0.05 s step of the physics under the commands in ``_U`` (ux, uy, dpsi per robot)."""
        pb = self._pb
        command_velocities(self.n, self._F, self._U, self._rec_of, self._vel, A_MAX)
        pb.set_space_bodies(self._space, self._fields_set, self._set_buf)
        for _ in range(SUBSTEPS):
            self._space.step(K.DT / SUBSTEPS)
        self._get_buf.clear()
        pb.get_space_bodies(self._space, self._fields_get, self._get_buf)
        rec = np.frombuffer(self._get_buf.float_buf(), dtype=np.float64)
        self.wall_contacts += read_back(
            self.n,
            self._F,
            self._I,
            rec,
            self._rec_of,
            self._walls,
            self._n_walls,
            self._A.gm[0],
            self._A.cptr[0],
            self._A.cidx[0],
            ROBOT_RADIUS + CONTACT_TOL,
        )

    def place(self, x: Any, y: Any, heading: Any = None) -> None:
        """Put the first len(x) robots at (x, y) at rest (and turn them to ``heading``): for tests."""
        m = len(x)
        for i in range(m):
            self._F[K.F_X, i] = float(x[i])
            self._F[K.F_Y, i] = float(y[i])
            self._F[K.F_VX, i] = 0.0
            self._F[K.F_VY, i] = 0.0
            if heading is not None:
                self._F[K.F_PSI, i] = float(heading[i])
            self._bodies[i].position = (float(x[i]), float(y[i]))
            self._bodies[i].velocity = (0.0, 0.0)

    def overlaps(self) -> tuple[float, float]:
        """(largest robot-robot, largest robot-wall) overlap of the discs now [m]; 0 when none."""
        rr, rw = overlaps(self._F[K.F_X], self._F[K.F_Y], self.n, ROBOT_RADIUS, self._walls, self._n_walls)
        return float(rr), float(rw)

    def positions(self) -> np.ndarray:
        """The robots' current positions, (n, 2)."""
        return np.stack([self._F[K.F_X, : self.n], self._F[K.F_Y, : self.n]], axis=1).copy()

    def _done_samples(self) -> int:
        """Log samples written so far (the log holds at most ``_n_samples``)."""
        return min(self.step // K.LOG_EVERY, self._n_samples)

    def fitness(self) -> float:
        value = float(self._kernel.run_fitness(self._params, self.n, self._A, 0))
        check_run_time(self.case, self._A.stats, np.array([value]))
        return value

    def field(self, name: str) -> np.ndarray:
        """The run's named field ``name``, a (1, n_robots) view (:meth:`swarmkit.sim.engine.Batch.field`)."""
        return named_field(self._controller, self.arrays, name)

    def _clamped(self) -> int:
        """The controller's ``clamped`` counter (case A's decisions at a clamped state), 0 without it."""
        counters = self._kernel_counters
        return int(self._A.stats[0, K.S_FREE + counters.index("clamped")]) if "clamped" in counters else 0

    def result(self) -> dict[str, Any]:
        """This run's arrays (unpadded robots axis), for :func:`simulate` to assemble."""
        done = self._done_samples()
        A = self._A
        return {
            "n": self.n,
            "fitness": self.fitness(),
            "log_fitness": A.lf[0, :done].copy(),
            "log_x": A.lx[0, :done, : self.n].copy(),
            "log_y": A.ly[0, :done, : self.n].copy(),
            "log_heading": A.lh[0, :done, : self.n].copy(),
            "log_state": A.ls[0, :done, : self.n].copy(),
            "counts": A.counts[0].copy(),
            "n_decisions": int(A.stats[0, K.S_NDEC]),
            "n_clamped": self._clamped(),
            "done_samples": done,
        }


# --- many runs ----------------------------------------------------------------------------------------
def _simulate_one(args: tuple[Any, Any, float, bool]) -> dict[str, Any]:
    case, spec, duration, log = args  # a case from another process is rebuilt by the registry's pickling
    run = RigidRun(case, spec, duration, log=log)
    run.advance()
    return run.result()


_POOL: dict[int, ProcessPoolExecutor] = {}


def _pool(processes: int) -> ProcessPoolExecutor:
    """A process pool kept for the life of the process (workers pay the imports once)."""
    if processes not in _POOL:
        import multiprocessing as mp

        _POOL[processes] = ProcessPoolExecutor(max_workers=processes, mp_context=mp.get_context("spawn"))
    return _POOL[processes]


def default_processes() -> int:
    """Worker processes when none are asked for: the CPUs this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def simulate(
    case: CaseStudy,
    runs: Sequence[Any],
    duration: float,
    *,
    log: bool = True,
    processes: int | None = None,
):
    """Simulate runs under pymunk and return a :class:`swarmkit.sim.engine.BatchResult` (same fields and
    padding as the numba engine's). Runs are spread over ``processes`` worker processes (None: one per
    CPU; 1, or a batch of fewer than :data:`IN_PROCESS_WORK` robot-steps: in this process); a run's result
    does not depend on the number."""
    runs = list(runs)
    if not runs:
        raise SwarmkitError("a batch needs at least one run")
    if processes is None:
        processes = default_processes()
    if isinstance(processes, bool) or not isinstance(processes, int | np.integer) or processes < 1:
        raise SwarmkitError(f"processes={processes!r}: expected a whole number >= 1")
    jobs = [(case, spec, duration, log) for spec in runs]
    try:
        work = sum(int(spec.n_robots) for spec in runs) * float(duration) * STEPS_PER_SECOND
    except (TypeError, ValueError, AttributeError):
        work = math.inf  # let the validation below name the problem
    # validate everything first (the run layout checks case, runs and duration, naming the run by its
    # index here), so that a bad run fails with its message before any run or worker starts
    allocate(case, runs, duration, log=False)
    if processes == 1 or len(runs) == 1 or (work < IN_PROCESS_WORK and int(processes) not in _POOL):
        parts = [_simulate_one(job) for job in jobs]
    else:
        parts = list(_pool(int(processes)).map(_simulate_one, jobs, chunksize=1))
    n_runs = len(parts)
    max_n = max(p["n"] for p in parts)
    done = parts[0]["done_samples"]
    shape = (n_runs, done, max_n)
    lx = np.full(shape, np.nan, np.float32)
    ly = np.full(shape, np.nan, np.float32)
    lh = np.full(shape, np.nan, np.float32)
    ls = np.full(shape, -1, np.int8)
    lf = np.full((n_runs, done), np.nan)
    for r, p in enumerate(parts):
        n = p["n"]
        lx[r, :, :n] = p["log_x"]
        ly[r, :, :n] = p["log_y"]
        lh[r, :, :n] = p["log_heading"]
        ls[r, :, :n] = p["log_state"]
        lf[r] = p["log_fitness"]
    return BatchResult(
        case=case.name,
        duration=float(duration),
        n_robots=np.array([p["n"] for p in parts], np.int64),
        fitness=np.array([p["fitness"] for p in parts], np.float64),
        log_time=(np.arange(1, done + 1) * (K.LOG_EVERY / STEPS_PER_SECOND)).astype(np.float64),
        log_fitness=lf,
        log_x=lx,
        log_y=ly,
        log_heading=lh,
        log_state=ls,
        counts=np.stack([p["counts"] for p in parts]),
        n_decisions=np.array([p["n_decisions"] for p in parts], np.int64),
        n_clamped=np.array([p["n_clamped"] for p in parts], np.int64),
    )
