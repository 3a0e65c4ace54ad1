"""The random rooms-and-corridors generator: a tile grid of rooms and corridors, and its wall segments.

A re-implementation of the original's generator (a modified RogueBasin "simple dungeon generator") with the
parameters of the paper's runs; docs/arenas.md ("Random rooms-and-corridors arenas") gives the algorithm step
by step and the differences from the original. Kept apart from :mod:`swarmkit.sim.arenas`, which turns the
segments into an :class:`~swarmkit.sim.arenas.Arena` (:func:`swarmkit.sim.arenas.random_rooms`), because the
generator is a self-contained piece of integer tile geometry with its own tests. Every draw comes from the
``numpy.random.Generator`` passed in (the run's ``arena`` stream).
"""

from __future__ import annotations

import numpy as np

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


def grid_walls(grid: np.ndarray) -> np.ndarray:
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
    """The tile grid behind :func:`swarmkit.sim.arenas.random_rooms` (same draws from ``rng``), for tests and
    inspection."""
    return _tiles(*_layout(rng))
