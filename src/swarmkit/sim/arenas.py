"""Arenas: the wall segments robots move between, and where they may be spawned.

An :class:`Arena` is a set of wall segments in agent coordinates plus the two numbers the engine needs to
place robots and food in it (a spawn box and a ray length for the free-space test). Four sources:

* :func:`square` — the square arenas of the paper (``square20``: walls at ±20 m, the paper's "20 × 20 m"
  being the half-width; ``square10``: ±10 m);
* :func:`random_rooms` — the rooms-and-corridors generator of the original (a modified RogueBasin dungeon
  generator), re-written here, seeded by the caller's generator and without its crash path;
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
from swarmkit.sim import geometry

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
# Random rooms-and-corridors arenas (docs/arenas.md, "Random rooms-and-corridors arenas")

#: The SI_framework call of the original generator.
GRID = 30  # tiles per side
N_ROOMS = 5
ROOM_MIN, ROOM_MAX = 5, 20  # tiles per room side
RANDOM_CONNECTIONS = 1
RANDOM_SPURS = 3
TILE = 2.0  # metres per tile

_STONE, _FLOOR, _WALL = 0, 1, 2

Room = tuple[int, int, int, int]  # x (column), y (row), w, h in tiles
Corridor = list[tuple[int, int]]  # 2 or 3 points (column, row): straight, or L with one elbow


def _randint(rng: np.random.Generator, lo: int, hi: int) -> int:
    """Uniform integer on lo..hi inclusive (Python's ``random.randint``)."""
    return int(rng.integers(lo, hi + 1))


def _elbow(x1: int, y1: int, x2: int, y2: int, join: str) -> Corridor:
    """Corridor from (x1, y1) to (x2, y2): straight if they share a row or column, else an L.

    ``join`` picks the elbow: "top" turns at (x1, y2), "bottom" at (x2, y1). The original forced "top"
    whenever an end lay in one of the grid's last two rows (an operator-precedence slip); kept, since it is
    harmless and shapes the arenas as they were run.
    """
    if x1 == x2 or y1 == y2:
        return [(x1, y1), (x2, y2)]
    if {GRID - 1, GRID - 2} & {y1, y2}:
        join = "top"
    if join == "top":
        return [(x1, y1), (x1, y2), (x2, y2)]
    return [(x1, y1), (x2, y1), (x2, y2)]


def _join(rng: np.random.Generator, room_a: Room, room_b: Room) -> Corridor:
    """The corridor that joins two rooms (the original's rule, with its intended ±1 end offset).

    The rooms are taken in order of x. Overlapping columns: a vertical corridor at a random column of the
    first room's overlap, spanning the rows between the rooms. Overlapping rows: a horizontal one. Neither:
    an L from just outside one room to just outside the other, its elbow chosen at random. (The original
    offset the ends of the vertical corridor by ±5 instead of ±1, which left corridors short of both rooms
    and crashed when they ran off the grid: the defect fixed here.)
    """
    (x1, y1, w1, h1), (x2, y2, w2, h2) = sorted((room_a, room_b), key=lambda r: r[0])
    x1e, y1e, x2e, y2e = x1 + w1 - 1, y1 + h1 - 1, x2 + w2 - 1, y2 + h2 - 1
    if x1 < x2 + w2 and x2 < x1 + w1:  # columns overlap
        jx = _randint(rng, x2, x1e)
        ys = sorted((y1, y2, y1e, y2e))
        return _elbow(jx, ys[1] + 1, jx, ys[2] - 1, "either")
    if y1 < y2 + h2 and y2 < y1 + h1:  # rows overlap
        jy = _randint(rng, y2, y1e) if y2 > y1 else _randint(rng, y1, y2e)
        xs = sorted((x1, x2, x1e, x2e))
        return _elbow(xs[1] + 1, jy, xs[2] - 1, jy, "either")
    if rng.integers(2) == 0:  # "top"
        if y2 > y1:
            return _elbow(x1e + 1, _randint(rng, y1, y1e), _randint(rng, x2, x2e), y2 - 1, "bottom")
        return _elbow(_randint(rng, x1, x1e), y1 - 1, x2 - 1, _randint(rng, y2, y2e), "top")
    if y2 > y1:  # "bottom"
        return _elbow(_randint(rng, x1, x1e), y1e + 1, x2 - 1, _randint(rng, y2, y2e), "top")
    return _elbow(x1e + 1, _randint(rng, y1, y1e), _randint(rng, x2, x2e), y2e + 1, "bottom")


def _layout(rng: np.random.Generator) -> tuple[list[Room], list[Corridor]]:
    """Rooms and corridors: 5 overlapping rooms, k joined to k+1, 1 random join, 3 spurs."""
    rooms: list[Room] = []
    for _ in range(N_ROOMS):  # overlap allowed: every room is accepted, so exactly N_ROOMS
        w = _randint(rng, ROOM_MIN, ROOM_MAX)
        h = _randint(rng, ROOM_MIN, ROOM_MAX)
        rooms.append((_randint(rng, 1, GRID - w - 1), _randint(rng, 1, GRID - h - 1), w, h))
    corridors = [_join(rng, rooms[k], rooms[k + 1]) for k in range(N_ROOMS - 1)]
    for _ in range(RANDOM_CONNECTIONS):
        a = rooms[_randint(rng, 0, N_ROOMS - 1)]
        b = rooms[_randint(rng, 0, N_ROOMS - 1)]
        corridors.append(_join(rng, a, b))
    for _ in range(RANDOM_SPURS):  # a corridor from a random 1-tile "room" (not itself painted) to a room
        spur = (_randint(rng, 2, GRID - 2), _randint(rng, 2, GRID - 2), 1, 1)
        corridors.append(_join(rng, spur, rooms[_randint(rng, 0, N_ROOMS - 1)]))
    return rooms, corridors


def _tiles(rooms: list[Room], corridors: list[Corridor]) -> np.ndarray:
    """The tile grid (rows = y, columns = x), padded by one tile on every side: stone, floor or wall.

    Walls are the stone tiles 8-adjacent to floor. The original only walled floor tiles in rows and columns
    1..28, so a corridor reaching the grid's edge opened the arena to the outside; the padding walls every
    floor tile, which closes every arena.
    """
    grid = np.full((GRID + 2, GRID + 2), _STONE, dtype=np.int8)
    floor = np.zeros_like(grid, dtype=bool)
    for x, y, w, h in rooms:
        floor[y + 1 : y + h + 1, x + 1 : x + w + 1] = True
    for corridor in corridors:
        for (xa, ya), (xb, yb) in zip(corridor[:-1], corridor[1:], strict=True):
            floor[min(ya, yb) + 1 : max(ya, yb) + 2, min(xa, xb) + 1 : max(xa, xb) + 2] = True
    near = np.zeros_like(floor)
    padded = np.pad(floor, 1)
    for dr in (-1, 0, 1):
        for dc in (-1, 0, 1):
            near |= padded[1 + dr : GRID + 3 + dr, 1 + dc : GRID + 3 + dc]
    grid[near] = _WALL
    grid[floor] = _FLOOR
    return grid


def _floor_cells(grid: np.ndarray) -> np.ndarray:
    """Unit cells of the tile-centre lattice (corners = 4 tile centres) that have a floor corner.

    Their union is the free space: a cell with a floor corner has no stone corner (stone next to floor is
    wall), so every lattice edge between a floor cell and any other cell joins two wall tiles.
    """
    f = grid == _FLOOR
    return f[:-1, :-1] | f[:-1, 1:] | f[1:, :-1] | f[1:, 1:]


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Maximal runs [a, b] (inclusive) of True in a 1-d mask."""
    padded = np.concatenate(([False], mask, [False]))
    d = np.diff(padded.astype(np.int8))
    return list(zip(np.flatnonzero(d == 1).tolist(), (np.flatnonzero(d == -1) - 1).tolist(), strict=True))


def _edges(grid: np.ndarray) -> tuple[list[tuple[int, int, int, int, int]], tuple[float, float]]:
    """Wall segments on the tile lattice, with their multiplicity, and the original's centring offset.

    Returns ``(row0, col0, row1, col1, multiplicity)`` tuples in padded tile indices and the mean
    (column, row) of the original's segment endpoints. A lattice edge joining two wall tiles is

    * a boundary of the free space when exactly one of its two cells is a floor cell: emitted once;
    * a wall standing inside free space (floor cells on both sides): emitted twice, so that it blocks
      robots as before but leaves the even-odd free-space test exact (two coincident segments add an even
      number of crossings to every ray);
    * dropped when neither cell is a floor cell: such edges (the rungs and outer lines of two-tile-thick
      walls, the original's "ladder" artefacts) lie where no robot, probe or look-ahead can reach without
      first crossing a boundary, so dropping them changes no physics and only fixes the free-space test.

    Runs of edges of the same kind along a row or column are merged into one segment, as the original
    merged runs of wall tiles.
    """
    cells = _floor_cells(grid)
    wall = grid == _WALL
    nr, nc = grid.shape
    out: list[tuple[int, int, int, int, int]] = []
    # Horizontal edges (r, c)-(r, c+1): cells (r-1, c) above and (r, c) below.
    h_edge = wall[:, :-1] & wall[:, 1:]
    cell_pad = np.pad(cells, ((1, 1), (0, 0)))  # rows -1..nr-1 -> index 0..nr
    h_kind = np.where(h_edge, cell_pad[:-1, :].astype(np.int8) + cell_pad[1:, :], 0)
    for r in range(nr):
        for m in (1, 2):
            for a, b in _runs(h_kind[r] == m):
                out.append((r, a, r, b + 1, m))
    # Vertical edges (r, c)-(r+1, c): cells (r, c-1) left and (r, c) right.
    v_edge = wall[:-1, :] & wall[1:, :]
    cell_pad = np.pad(cells, ((0, 0), (1, 1)))
    v_kind = np.where(v_edge, cell_pad[:, :-1].astype(np.int8) + cell_pad[:, 1:], 0)
    for c in range(nc):
        for m in (1, 2):
            for a, b in _runs(v_kind[:, c] == m):
                out.append((a, c, b + 1, c, m))
    # The original centred on the mean endpoint of its own segments (every run of >= 2 wall tiles along
    # each row and column): keep that reference point, so arenas sit where the original's did.
    xs: list[int] = []
    ys: list[int] = []
    for r in range(nr):
        for a, b in _runs(wall[r]):
            if b > a:
                xs += [a, b]
                ys += [r, r]
    for c in range(nc):
        for a, b in _runs(wall[:, c]):
            if b > a:
                xs += [c, c]
                ys += [a, b]
    return out, (float(np.mean(xs)), float(np.mean(ys)))


def _rooms_walls(grid: np.ndarray) -> np.ndarray:
    """Wall segments [m] in agent coordinates for a tile grid (see :func:`_edges`)."""
    edges, (mcol, mrow) = _edges(grid)
    rows: list[tuple[float, float, float, float]] = []
    for r0, c0, r1, c1, mult in edges:
        # The original wrote file coordinates X = column·c, Y = −row·c, and the simulator read files with
        # swapped axes (agent x = file Y, agent y = file X): apply both, so arenas are the ones it ran.
        seg = (-(r0 - mrow) * TILE, (c0 - mcol) * TILE, -(r1 - mrow) * TILE, (c1 - mcol) * TILE)
        rows.extend([seg] * mult)
    return np.array(rows, dtype=np.float64).reshape(-1, 4)


def tile_to_agent(grid_row: float, grid_col: float, grid: np.ndarray) -> tuple[float, float]:
    """Agent coordinates [m] of a (padded) tile index of ``grid`` (for tests and plots)."""
    _, (mcol, mrow) = _edges(grid)
    return -(grid_row - mrow) * TILE, (grid_col - mcol) * TILE


def random_rooms_grid(rng: np.random.Generator) -> np.ndarray:
    """The tile grid behind :func:`random_rooms` (same draws from ``rng``), for tests and inspection."""
    return _tiles(*_layout(rng))


def random_rooms(rng: np.random.Generator) -> Arena:
    """A random rooms-and-corridors arena (the original's generator, docs/arenas.md), drawn from ``rng``.

    30 × 30 tiles of 2 m; 5 rooms of 5..20 tiles a side that may overlap; room k joined to room k+1, one
    random join and three spurs; walls around all floor; segments centred on the mean of the original's
    segment endpoints. Differences from the original (docs/arenas.md): corridors end at the rooms (±1, not
    the crashing ±5); every floor tile is walled (closed arenas); centring is exact (the original truncated
    to integers); walls inside free space are doubled and unreachable wall lines are dropped, which keeps
    every reachable wall and makes the free-space test exact.
    """
    return Arena.from_walls("random", _rooms_walls(random_rooms_grid(rng)))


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
    from swarmkit.data.io import atomic_path  # lazy: the engine imports this module; pyarrow is heavy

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
    "random_rooms_grid",
    "square",
    "write_wall_file",
]
