"""Arenas: the wall segments robots move between, and where they may be spawned.

An :class:`Arena` is a set of wall segments in agent coordinates plus the two numbers the engine needs to
place robots and food in it (a spawn box and a ray length for the free-space test). Four sources:

* :func:`square` — the square arenas of the paper (``square20``: walls at ±20 m, the paper's "20 × 20 m"
  being the half-width; ``square10``: ±10 m);
* :func:`random_rooms` — the rooms-and-corridors generator of the original (a modified RogueBasin dungeon
  generator), re-written in :mod:`swarmkit.sim.rooms`, seeded by the caller's generator and without its crash
  path;
* :func:`load_wall_file` — a documented, validated text format (``docs/arenas.md``);
* :func:`make_arena` — the one entry point that maps a config string to one of the above.

Free space is decided by :func:`swarmkit.sim.geometry.in_free_space` (an even-odd ray test), which the
engine also uses for food placement; :meth:`Arena.sample_points` batches it in one compiled call.
"""

from __future__ import annotations

import functools
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numba as nb
import numpy as np

from swarmkit.errors import SwarmkitError
from swarmkit.sim import geometry, rooms

#: Spawn box = this fraction of the walls' bounding box, per axis, about its centre (the original's 0.95).
SPAWN_FRACTION = 0.95

#: Accepted built-in arena names (besides a wall file's path).
ARENA_NAMES = ("square20", "square10", "random")


@nb.njit(cache=True)
def _free_mask(xs: np.ndarray, ys: np.ndarray, walls: np.ndarray, reach: float) -> np.ndarray:
    """``in_free_space`` for many points in one compiled call (the per-call overhead dominates otherwise)."""
    out = np.empty(xs.shape[0], dtype=np.bool_)
    n_walls = walls.shape[0]
    for i in range(xs.shape[0]):
        out[i] = geometry.in_free_space(xs[i], ys[i], walls, n_walls, reach)
    return out


def _as_walls(walls: object) -> np.ndarray:
    """Walls as a read-only, C-contiguous float64 (n, 4) array (the numba engine reads it directly)."""
    if (
        isinstance(walls, np.ndarray)
        and walls.dtype == np.float64
        and walls.flags.c_contiguous
        and not walls.flags.writeable
    ):
        arr = walls  # already frozen by us (or equivalent): share it
    else:
        arr = np.array(walls, dtype=np.float64, order="C")  # a private copy
    if arr.ndim != 2 or arr.shape[1] != 4:
        raise SwarmkitError(f"arena walls must be an (n, 4) array of x0, y0, x1, y1; got shape {arr.shape}")
    if not np.isfinite(arr).all():
        raise SwarmkitError("arena walls must be finite numbers; found NaN or infinity")
    arr.flags.writeable = False
    return arr


def _spawn_box_and_reach(walls: np.ndarray) -> tuple[tuple[float, float, float, float], float]:
    xs = walls[:, [0, 2]]
    ys = walls[:, [1, 3]]
    xmin, xmax, ymin, ymax = float(xs.min()), float(xs.max()), float(ys.min()), float(ys.max())
    cx, cy = 0.5 * (xmin + xmax), 0.5 * (ymin + ymax)
    hx, hy = 0.5 * SPAWN_FRACTION * (xmax - xmin), 0.5 * SPAWN_FRACTION * (ymax - ymin)
    # Every ray must leave the bounding box from any point inside it: longer than its diagonal, with margin.
    reach = 2.0 * math.hypot(xmax - xmin, ymax - ymin) + 1.0
    return (cx - hx, cx + hx, cy - hy, cy + hy), reach


@dataclass(frozen=True, eq=False)
class Arena:
    """Wall segments in agent coordinates, and where robots may be spawned.

    Attributes:
        name: ``"square20"``, ``"square10"``, ``"random"``, or the wall file's path.
        walls: float64 ``(n_walls, 4)``, one segment ``x0, y0, x1, y1`` [m] per row; C-contiguous, read-only.
        spawn_box: ``xmin, xmax, ymin, ymax``: 0.95 × the walls' bounding box about its centre.
        reach: ray length for :func:`geometry.in_free_space` (longer than the bounding box's diagonal).

    Equality compares the walls by value (a plain dataclass ``==`` would be ambiguous on an array).
    """

    name: str
    walls: np.ndarray
    spawn_box: tuple[float, float, float, float]
    reach: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "walls", _as_walls(self.walls))
        object.__setattr__(self, "spawn_box", tuple(float(v) for v in self.spawn_box))
        object.__setattr__(self, "reach", float(self.reach))

    @classmethod
    def from_walls(cls, name: str, walls: object) -> Arena:
        """An arena from its walls, with the spawn box and ray length derived from them."""
        arr = _as_walls(walls)
        if arr.shape[0] == 0:
            raise SwarmkitError(f"arena {name!r} has no walls; expected at least 3 segments")
        box, reach = _spawn_box_and_reach(arr)
        return cls(name=name, walls=arr, spawn_box=box, reach=reach)

    @property
    def n_walls(self) -> int:
        return int(self.walls.shape[0])

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``xmin, xmax, ymin, ymax`` of the walls (for plotting)."""
        xs, ys = self.walls[:, [0, 2]], self.walls[:, [1, 3]]
        return float(xs.min()), float(xs.max()), float(ys.min()), float(ys.max())

    def contains(self, x: float, y: float) -> bool:
        """Whether (x, y) lies in the free space the walls enclose (:func:`geometry.in_free_space`)."""
        return bool(geometry.in_free_space(float(x), float(y), self.walls, self.n_walls, self.reach))

    def contains_many(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """:meth:`contains` for arrays of points, in one compiled call."""
        xs = np.ascontiguousarray(x, dtype=np.float64).ravel()
        ys = np.ascontiguousarray(y, dtype=np.float64).ravel()
        return _free_mask(xs, ys, self.walls, self.reach)

    def sample_points(
        self, rng: np.random.Generator, n: int, *, max_candidates: int | None = None
    ) -> np.ndarray:
        """``n`` points uniform in the free space within the spawn box, float64 ``(n, 2)``.

        Rejection sampling: candidates uniform in the spawn box, kept in draw order when the free-space test
        accepts them. Candidates are drawn in batches sized from the acceptance rate seen so far, so that
        a typical call is one compiled pass. A degenerate arena (no free space in the box) would loop
        forever; after ``max_candidates`` (default ``max(100_000, 1000 n)``) rejected draws it raises.
        The result depends only on ``rng``'s state and ``n`` (same seed, same points).
        """
        n = int(n)
        if n < 0:
            raise SwarmkitError(f"number of points to sample must be >= 0, got {n}")
        out = np.empty((n, 2), dtype=np.float64)
        if n == 0:
            return out
        limit = max(100_000, 1000 * n) if max_candidates is None else int(max_candidates)
        xmin, xmax, ymin, ymax = self.spawn_box
        got = drawn = accepted = 0
        while got < n:
            if drawn >= limit:
                raise SwarmkitError(
                    f"arena {self.name!r}: found only {got} of {n} free points in {drawn} random draws in "
                    f"its spawn box x in [{xmin:g}, {xmax:g}], y in [{ymin:g}, {ymax:g}]; expected walls "
                    "that enclose free space"
                )
            rate = max(accepted / drawn, 0.05) if drawn else 1.0
            m = min(int(math.ceil((n - got) / rate * 1.25)) + 8, limit - drawn)
            xs = rng.uniform(xmin, xmax, m)
            ys = rng.uniform(ymin, ymax, m)
            ok = np.flatnonzero(_free_mask(xs, ys, self.walls, self.reach))
            drawn += m
            accepted += ok.size
            take = ok[: n - got]
            out[got : got + take.size, 0] = xs[take]
            out[got : got + take.size, 1] = ys[take]
            got += take.size
        return out

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Arena):
            return NotImplemented
        return (
            self.name == other.name
            and self.spawn_box == other.spawn_box
            and self.reach == other.reach
            and np.array_equal(self.walls, other.walls)
        )

    def __hash__(self) -> int:
        return hash((self.name, self.walls.tobytes(), self.spawn_box, self.reach))

    def __repr__(self) -> str:
        return f"Arena(name={self.name!r}, n_walls={self.n_walls}, spawn_box={self.spawn_box})"


# ------------------------------------------------------------------------------------------------------------
# Square arenas


def square(half_width: float, name: str | None = None) -> Arena:
    """The square arena with walls at x, y = ±half_width (so 2·half_width metres across)."""
    h = float(half_width)
    if not (math.isfinite(h) and h > 0):
        raise SwarmkitError(
            f"square arena half-width must be a positive number of metres, got {half_width!r}"
        )
    walls = [(-h, -h, h, -h), (h, -h, h, h), (h, h, -h, h), (-h, h, -h, -h)]
    return Arena.from_walls(name if name is not None else f"square{h:g}", walls)


#: Walls at ±20 m: 40 m × 40 m, the paper's "20 × 20 m" (its half-width); the training arena.
SQUARE20 = square(20.0, "square20")
#: Walls at ±10 m: 20 m × 20 m, the paper's "10 × 10 m"; validation set 2.
SQUARE10 = square(10.0, "square10")


# ------------------------------------------------------------------------------------------------------------
# Random rooms-and-corridors arenas (the generator: swarmkit.sim.rooms)


def random_rooms(rng: np.random.Generator) -> Arena:
    """A random rooms-and-corridors arena (the original's generator, docs/arenas.md), drawn from ``rng``.

    30 × 30 tiles of 2 m; 5 rooms of 5..20 tiles a side that may overlap; room k joined to room k+1, one
    random join and three spurs; walls around all floor; segments centred on the mean of the original's
    segment endpoints. Differences from the original (docs/arenas.md): corridors end at the rooms (±1, not
    the crashing ±5); every floor tile is walled (closed arenas); centring is exact (the original truncated
    to integers); walls inside free space are doubled and unreachable wall lines are dropped, which keeps
    every reachable wall and makes the free-space test exact.
    """
    return Arena.from_walls("random", rooms.grid_walls(rooms.random_rooms_grid(rng)))


# ------------------------------------------------------------------------------------------------------------
# Wall files (format: docs/arenas.md)


#: Cells along the longer side of the raster that :func:`check_enclosed` floods (gaps narrower than about
#: one cell, 1/256 of the arena's extent, are not seen).
RASTER_CELLS = 256


@nb.njit(cache=True)
def _flood_from_border(blocked: np.ndarray) -> np.ndarray:
    """Cells reachable from the raster's border through unblocked cells (4-connected)."""
    nx, ny = blocked.shape
    seen = np.zeros((nx, ny), dtype=np.bool_)
    stack = np.empty((nx * ny, 2), dtype=np.int64)  # every cell is pushed at most once
    top = 0
    for i in range(nx):
        for j in range(ny):
            if (i == 0 or j == 0 or i == nx - 1 or j == ny - 1) and not blocked[i, j]:
                seen[i, j] = True
                stack[top, 0] = i
                stack[top, 1] = j
                top += 1
    while top > 0:
        top -= 1
        i, j = stack[top, 0], stack[top, 1]
        for k in range(4):
            a = i + (1 if k == 0 else -1 if k == 1 else 0)
            b = j + (1 if k == 2 else -1 if k == 3 else 0)
            if 0 <= a < nx and 0 <= b < ny and not blocked[a, b] and not seen[a, b]:
                seen[a, b] = True
                stack[top, 0] = a
                stack[top, 1] = b
                top += 1
    return seen


def check_enclosed(arena: Arena, where: str | None = None) -> None:
    """Raise unless the walls enclose free space and no free point can walk out of the arena.

    A ray-parity test alone cannot tell an open outline (say, a square missing one side) from a closed one:
    points inside the open square still count as "free". So the walls are rasterised (each segment sampled
    densely, which leaves an 8-connected barrier that no 4-connected path crosses), the raster is flooded
    from its border, and every unblocked cell centre is put to :meth:`Arena.contains`: a free centre that
    the flood reaches means an opening in the walls; no free centre off the flood means no enclosed space.
    """
    where = where or f"arena {arena.name!r}"
    xmin, xmax, ymin, ymax = arena.bounds
    h = max(xmax - xmin, ymax - ymin) / RASTER_CELLS
    # Two cells of margin; an irrational offset keeps cell centres off the round numbers walls sit on.
    x0 = xmin - (2.0 + 0.1180339887) * h
    y0 = ymin - (2.0 + 0.1180339887) * h
    nx = int(math.ceil((xmax - x0) / h)) + 3
    ny = int(math.ceil((ymax - y0) / h)) + 3
    blocked = np.zeros((nx, ny), dtype=bool)
    for ax, ay, bx, by in arena.walls:
        k = int(math.ceil(math.hypot(bx - ax, by - ay) / (0.25 * h))) + 1
        t = np.linspace(0.0, 1.0, k)
        blocked[
            ((ax + t * (bx - ax) - x0) // h).astype(int), ((ay + t * (by - ay) - y0) // h).astype(int)
        ] = True
    outside = _flood_from_border(blocked)
    ii, jj = np.nonzero(~blocked)
    free = arena.contains_many(x0 + (ii + 0.5) * h, y0 + (jj + 0.5) * h)
    leak = free & outside[ii, jj]
    if leak.any():
        px, py = x0 + (ii[leak][0] + 0.5) * h, y0 + (jj[leak][0] + 0.5) * h
        raise SwarmkitError(
            f"{where}: the walls are not closed: the point ({px:.3g}, {py:.3g}) "
            "counts as free space, but a path leads from it out of the arena without crossing a wall; "
            "expected walls that enclose the free space"
        )
    if not free.any():
        raise SwarmkitError(
            f"{where}: the walls enclose no free space (no point of a {nx} x {ny} grid over them is inside); "
            "expected closed walls"
        )


def load_wall_file(path: str | os.PathLike[str]) -> Arena:
    """An arena from a wall file: one segment ``x0 y0 x1 y1`` [m] per line (rules in docs/arenas.md).

    Numbers are agent coordinates, separated by whitespace; ``#`` starts a comment; blank lines are
    skipped. Raises :class:`SwarmkitError` naming the file (and line) for a missing or unreadable file, a
    line that is not four finite numbers, a zero-length segment, fewer than 3 segments, walls that are
    not closed, or walls that enclose no free space (:func:`check_enclosed`).
    """
    p = Path(path)
    if not p.is_file():
        raise SwarmkitError(f"wall file {str(path)!r} does not exist or is not a file; expected a wall file")
    st = p.stat()
    # Runs of a dataset may each name the same file: parse and check it once (an Arena is immutable).
    return _load_wall_file(str(path), str(p.resolve()), st.st_mtime_ns, st.st_size)


@functools.lru_cache(maxsize=64)
def _load_wall_file(name: str, resolved: str, _mtime_ns: int, _size: int) -> Arena:
    """Parse and validate a wall file (cached on its path, modification time and size)."""
    p = Path(resolved)
    shown = repr(name)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SwarmkitError(f"wall file {shown} cannot be read as UTF-8 text ({exc})") from None
    rows: list[list[float]] = []
    for lineno, line in enumerate(text.splitlines(), start=1):
        body = line.split("#", 1)[0].strip()
        if not body:
            continue
        where = f"wall file {shown}, line {lineno} ({line.strip()!r})"
        fields = body.split()
        if len(fields) != 4:
            raise SwarmkitError(f"{where}: found {len(fields)} fields; expected 4 numbers x0 y0 x1 y1")
        try:
            vals = [float(f) for f in fields]
        except ValueError:
            raise SwarmkitError(f"{where}: not a number; expected 4 numbers x0 y0 x1 y1 in metres") from None
        if not all(math.isfinite(v) for v in vals):
            raise SwarmkitError(f"{where}: expected finite numbers, found NaN or infinity")
        if vals[0] == vals[2] and vals[1] == vals[3]:
            raise SwarmkitError(f"{where}: zero-length segment; expected two different end points")
        rows.append(vals)
    if len(rows) < 3:
        raise SwarmkitError(
            f"wall file {shown}: found {len(rows)} segment(s); expected at least 3 that enclose free space"
        )
    arena = Arena.from_walls(name, rows)
    check_enclosed(arena, f"wall file {shown}")
    return arena


def write_wall_file(
    path: str | os.PathLike[str], arena: Arena | np.ndarray, *, comment: str | None = None
) -> None:
    """Write walls in the wall-file format (atomically), so a generated arena can be kept and reloaded.

    Numbers are written in their shortest exact form, so :func:`load_wall_file` reads back the same walls.
    """
    from swarmkit.atomic import atomic_path  # lazy: the engine imports this module; pyarrow is heavy

    walls = arena.walls if isinstance(arena, Arena) else _as_walls(arena)
    lines = [f"# {line}" for line in (comment or "").splitlines()]
    lines.append("# x0 y0 x1 y1 [m], agent coordinates (docs/arenas.md)")
    lines += [" ".join(repr(float(v)) for v in row) for row in walls]
    with atomic_path(path) as tmp:
        tmp.write_text("\n".join(lines) + "\n", encoding="utf-8")


def make_arena(spec: str, rng: np.random.Generator) -> Arena:
    """The arena a config string names: ``square20``, ``square10``, ``random`` or a wall file's path.

    ``rng`` is only drawn from for ``random`` (a new arena per call: pass the run's "arena" stream).
    """
    spec_s = str(spec)
    if spec_s == "square20":
        return SQUARE20
    if spec_s == "square10":
        return SQUARE10
    if spec_s == "random":
        return random_rooms(rng)
    p = Path(spec_s)
    if p.exists() or os.sep in spec_s or (os.altsep and os.altsep in spec_s) or p.suffix:
        return load_wall_file(p)
    raise SwarmkitError(
        f"unknown arena {spec_s!r}; expected one of {', '.join(ARENA_NAMES)} or the path of a wall file"
    )


__all__ = [
    "ARENA_NAMES",
    "check_enclosed",
    "SQUARE10",
    "SQUARE20",
    "Arena",
    "load_wall_file",
    "make_arena",
    "random_rooms",
    "square",
    "write_wall_file",
]
