"""Tests of swarmkit.sim.arenas: square arenas, random rooms, wall files, sampling."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from swarmkit.errors import SwarmkitError
from swarmkit.sim import arenas as A
from swarmkit.sim import rooms as R
from swarmkit.sim.arenas import Arena
from swarmkit.sim.rooms import GRID, ROOM_MAX, ROOM_MIN, TILE

SEEDS = st.integers(min_value=0, max_value=2**32 - 1)


# --- helpers


def _truth(grid: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Ground truth from the tile grid: whether each point lies in a lattice cell with a floor corner."""
    x0, y0 = R.tile_to_agent(0, 0, grid)  # agent x = -(row - mrow) * TILE, y = (col - mcol) * TILE
    rows = -(pts[:, 0] - x0) / TILE
    cols = (pts[:, 1] - y0) / TILE
    f = grid == 1
    cells = f[:-1, :-1] | f[:-1, 1:] | f[1:, :-1] | f[1:, 1:]
    ri, ci = np.floor(rows).astype(int), np.floor(cols).astype(int)
    ok = (ri >= 0) & (ci >= 0) & (ri < cells.shape[0]) & (ci < cells.shape[1])
    out = np.zeros(len(pts), dtype=bool)
    out[ok] = cells[ri[ok], ci[ok]]
    return out


def _leaks(arena: Arena, start: np.ndarray, h: float = 0.5) -> bool:
    """Flood-fill a raster of the (axis-aligned) walls from ``start``; True if it reaches the raster's edge.

    Independent of how the generator builds its walls: it only looks at the segments.
    """
    xmin, xmax, ymin, ymax = arena.bounds
    x0, y0 = xmin - 2.0, ymin - 2.0
    nx, ny = int(np.ceil((xmax - xmin + 4.0) / h)), int(np.ceil((ymax - ymin + 4.0) / h))
    blocked = np.zeros((nx, ny), dtype=bool)
    eps = 1e-9
    for ax, ay, bx, by in arena.walls:
        assert ax == bx or ay == by, "random arenas have axis-aligned walls"
        i0 = int(np.floor((min(ax, bx) - x0 - eps) / h))
        i1 = int(np.floor((max(ax, bx) - x0 + eps) / h))
        j0 = int(np.floor((min(ay, by) - y0 - eps) / h))
        j1 = int(np.floor((max(ay, by) - y0 + eps) / h))
        blocked[i0 : i1 + 1, j0 : j1 + 1] = True
    i, j = int((start[0] - x0) / h), int((start[1] - y0) / h)
    if blocked[i, j]:
        return False  # caller picks another start
    reach = np.zeros_like(blocked)
    reach[i, j] = True
    while True:
        grown = reach.copy()
        grown[1:, :] |= reach[:-1, :]
        grown[:-1, :] |= reach[1:, :]
        grown[:, 1:] |= reach[:, :-1]
        grown[:, :-1] |= reach[:, 1:]
        grown &= ~blocked
        if (grown == reach).all():
            break
        reach = grown
    return bool(reach[0, :].any() or reach[-1, :].any() or reach[:, 0].any() or reach[:, -1].any())


def _write(tmp_path: Path, text: str, name: str = "walls.txt") -> Path:
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


# --- squares


def test_square20_is_40m_across_with_spawn_box_at_19m() -> None:
    a = A.SQUARE20
    assert a.name == "square20"
    assert a.walls.dtype == np.float64 and a.walls.shape == (4, 4) and a.walls.flags.c_contiguous
    assert np.abs(a.walls).max() == 20.0
    assert a.spawn_box == (-19.0, 19.0, -19.0, 19.0)
    assert a.reach > np.hypot(40.0, 40.0)
    assert a.contains(0.0, 0.0) and a.contains(19.9, -19.9)
    assert not a.contains(20.1, 0.0) and not a.contains(-30.0, 5.0)
    assert A.SQUARE10.spawn_box == (-9.5, 9.5, -9.5, 9.5)
    assert A.square(3).name == "square3"


def test_walls_are_read_only_and_arena_compares_by_value() -> None:
    with pytest.raises(ValueError):
        A.SQUARE20.walls[0, 0] = 1.0
    assert A.square(20.0, "square20") == A.SQUARE20
    assert hash(A.square(20.0, "square20")) == hash(A.SQUARE20)
    assert A.square(10.0) != A.SQUARE20


@pytest.mark.parametrize("bad", [0, -1, float("nan"), float("inf")])
def test_square_rejects_bad_half_width(bad: float) -> None:
    with pytest.raises(SwarmkitError, match="half-width"):
        A.square(bad)


# --- sampling


def test_sample_points_in_free_space_uniform_and_deterministic() -> None:
    a = A.SQUARE20
    p = a.sample_points(np.random.default_rng(5), 4000)
    assert p.shape == (4000, 2) and p.dtype == np.float64
    assert (np.abs(p) <= 19.0).all()
    assert a.contains_many(p[:, 0], p[:, 1]).all()
    # Uniform on [-19, 19]^2: each quadrant holds a quarter (binomial sd ~ 0.007), mean ~ 0 (sd ~ 0.17).
    quad = (p[:, 0] > 0).astype(int) * 2 + (p[:, 1] > 0)
    assert np.allclose(np.bincount(quad, minlength=4) / 4000, 0.25, atol=0.03)
    assert np.all(np.abs(p.mean(axis=0)) < 0.8)
    q = a.sample_points(np.random.default_rng(5), 4000)
    assert np.array_equal(p, q)
    assert not np.array_equal(p, a.sample_points(np.random.default_rng(6), 4000))
    assert a.sample_points(np.random.default_rng(0), 0).shape == (0, 2)


def test_sample_points_rejects_holes() -> None:
    # A 20 m square with a 10 m square hole: nothing may be drawn in the hole.
    outer = [(-10, -10, 10, -10), (10, -10, 10, 10), (10, 10, -10, 10), (-10, 10, -10, -10)]
    inner = [(-5, -5, 5, -5), (5, -5, 5, 5), (5, 5, -5, 5), (-5, 5, -5, -5)]
    a = Arena.from_walls("donut", outer + inner)
    p = a.sample_points(np.random.default_rng(1), 2000)
    in_hole = (np.abs(p) < 5).all(axis=1)
    assert not in_hole.any()
    assert not a.contains(0.0, 0.0) and a.contains(7.0, 0.0)


def test_sample_points_on_degenerate_arena_stops_with_clear_error() -> None:
    # A square listed twice: every ray crosses an even number of walls, so every candidate is rejected.
    a = Arena.from_walls("doubled", np.vstack([A.SQUARE10.walls, A.SQUARE10.walls]))
    with pytest.raises(SwarmkitError, match="free points"):
        a.sample_points(np.random.default_rng(0), 5)


# --- random rooms


def test_layout_follows_the_generator_parameters_and_stays_on_the_grid() -> None:
    for seed in range(200):
        rooms, corridors = R._layout(np.random.default_rng(seed))
        assert len(rooms) == 5 and len(corridors) == 4 + 1 + 3
        for x, y, w, h in rooms:
            assert ROOM_MIN <= w <= ROOM_MAX and ROOM_MIN <= h <= ROOM_MAX
            assert 1 <= x and x + w <= GRID - 1 and 1 <= y and y + h <= GRID - 1
        room_tiles = np.zeros((GRID, GRID), dtype=bool)
        for x, y, w, h in rooms:
            room_tiles[y : y + h, x : x + w] = True
        near_room = room_tiles.copy()
        near_room[1:] |= room_tiles[:-1]
        near_room[:-1] |= room_tiles[1:]
        near_room[:, 1:] |= room_tiles[:, :-1]
        near_room[:, :-1] |= room_tiles[:, 1:]
        for corridor in corridors:
            assert 2 <= len(corridor) <= 3
            pts = np.array(corridor)
            # No crash path: every corridor lies on the grid (the original's ±5 offset ran off it).
            assert pts.min() >= 0 and pts.max() <= GRID - 1
            # ...and reaches a room (the ±5 offset left corridor pieces floating).
            tiles = np.zeros((GRID, GRID), dtype=bool)
            for (xa, ya), (xb, yb) in zip(corridor[:-1], corridor[1:], strict=True):
                tiles[min(ya, yb) : max(ya, yb) + 1, min(xa, xb) : max(xa, xb) + 1] = True
            assert (tiles & near_room).any(), (seed, corridor)


@settings(max_examples=30, deadline=None)
@given(seed=SEEDS)
def test_random_rooms_is_a_closed_usable_arena(seed: int) -> None:
    arena = A.random_rooms(np.random.default_rng(seed))
    grid = R.random_rooms_grid(np.random.default_rng(seed))
    assert arena.name == "random"
    assert arena.walls.dtype == np.float64 and arena.walls.flags.c_contiguous and arena.n_walls >= 4
    # Deterministic per seed.
    assert arena == A.random_rooms(np.random.default_rng(seed))
    # Free space exists, and sampled points lie in it by the tile grid's ground truth.
    pts = arena.sample_points(np.random.default_rng(seed + 1), 200)
    assert _truth(grid, pts).all()
    xmin, xmax, ymin, ymax = arena.spawn_box
    assert ((pts[:, 0] >= xmin) & (pts[:, 0] <= xmax) & (pts[:, 1] >= ymin) & (pts[:, 1] <= ymax)).all()
    # The free-space test agrees with the ground truth everywhere (walls inside free space are doubled,
    # unreachable ones dropped, so even-odd is exact).
    bx0, bx1, by0, by1 = arena.bounds
    rng = np.random.default_rng(seed + 2)
    probe = np.column_stack([rng.uniform(bx0 - 3, bx1 + 3, 1500), rng.uniform(by0 - 3, by1 + 3, 1500)])
    assert np.array_equal(arena.contains_many(probe[:, 0], probe[:, 1]), _truth(grid, probe))
    # Closed: a flood fill of the rasterised walls from a free point never escapes.
    for start in pts[:10]:
        assert not _leaks(arena, start)


def test_random_rooms_differ_between_seeds_and_have_original_scale() -> None:
    walls = [A.random_rooms(np.random.default_rng(s)).walls for s in range(50)]
    assert len({w.tobytes() for w in walls}) == 50
    for w in walls:
        # Tile lattice of 2 m: every coordinate is a multiple of 2 m from the first wall's.
        assert np.allclose(np.mod(w[:, [0, 2]] - w[0, 0] + 1e-9, TILE), 0, atol=1e-6)
        assert np.allclose(np.mod(w[:, [1, 3]] - w[0, 1] + 1e-9, TILE), 0, atol=1e-6)
        # 30 tiles of 2 m plus the padding ring: never wider than 62 m.
        assert np.ptp(w[:, [0, 2]]) <= 62.0 and np.ptp(w[:, [1, 3]]) <= 62.0


# --- wall files


SQUARE_FILE = """# a 10 m square
-5 -5 5 -5
5 -5 5 5     # right wall

5 5 -5 5
\t-5 5 -5 -5
"""


def test_load_wall_file_reads_comments_blank_lines_and_tabs(tmp_path: Path) -> None:
    p = _write(tmp_path, SQUARE_FILE)
    a = A.load_wall_file(p)
    assert a.name == str(p)
    assert a.walls.shape == (4, 4)
    assert a.spawn_box == (-4.75, 4.75, -4.75, 4.75)
    assert a.contains(0, 0) and not a.contains(6, 0)


FUNNEL_FILE = """# funnel: a closed bow-tie with a 4 m wide neck at x = 0 (the example of docs/arenas.md)
-8 -8   0 -2     # x0 y0 x1 y1, metres
 0 -2   8 -8
 8 -8   8  8
 8  8   0  2
 0  2  -8  8
-8  8  -8 -8
"""


def test_funnel_example_of_the_docs_loads(tmp_path: Path) -> None:
    a = A.load_wall_file(_write(tmp_path, FUNNEL_FILE))
    assert a.contains(0.0, 0.0) and a.contains(6.0, 5.0)
    assert not a.contains(0.0, 3.0) and not a.contains(0.0, -3.0)  # outside the neck
    p = a.sample_points(np.random.default_rng(0), 500)
    # Inside the bow-tie: |y| below the slanted walls y = ±(2 + 0.75 |x|).
    assert (np.abs(p[:, 1]) < 2 + 0.75 * np.abs(p[:, 0])).all()


def test_load_wall_file_reads_the_original_format_without_trailing_newline(tmp_path: Path) -> None:
    p = _write(
        tmp_path, "-20.0 -20.0 20.0 -20.0\n20.0 -20.0 20.0 20.0\n20.0 20.0 -20.0 20.0\n-20.0 20.0 -20.0 -20.0"
    )
    assert np.array_equal(A.load_wall_file(p).walls, A.SQUARE20.walls)


def test_wall_file_round_trip_of_a_random_arena(tmp_path: Path) -> None:
    arena = A.random_rooms(np.random.default_rng(3))
    p = tmp_path / "rooms.txt"
    A.write_wall_file(p, arena, comment="random rooms, seed 3")
    back = A.load_wall_file(p)
    assert np.array_equal(back.walls, arena.walls)
    assert back.spawn_box == arena.spawn_box
    assert p.read_text().startswith("# random rooms, seed 3\n")


@pytest.mark.parametrize(
    ("text", "match"),
    [
        (SQUARE_FILE + "1 2 3\n", r"line 7 \('1 2 3'\): found 3 fields; expected 4"),
        (SQUARE_FILE + "1 2 3 4 5\n", r"line 7 .*found 5 fields"),
        (SQUARE_FILE + "1 2 x 4\n", r"line 7 \('1 2 x 4'\): not a number"),
        (SQUARE_FILE + "1 nan 3 4\n", r"line 7 .*finite"),
        (SQUARE_FILE + "1 2 inf 4\n", r"line 7 .*finite"),
        (SQUARE_FILE + "1 2 1 2\n", r"line 7 .*zero-length"),
        ("0 0 1 0\n1 0 1 1\n", r"found 2 segment\(s\); expected at least 3"),
        ("# nothing\n\n", r"found 0 segment"),
        # A square missing one side: points inside pass a parity test, yet robots could walk out.
        ("0 0 10 0\n10 0 10 10\n10 10 0 10\n", r"not closed"),
        # A square with a 0.5 m gap in one wall.
        ("0 0 10 0\n10 0 10 10\n10 10 0 10\n0 10 0 5.5\n0 5 0 0\n", r"not closed"),
        # A closed square listed twice: every ray crosses an even number of walls, so nothing is free.
        (SQUARE_FILE * 2, r"enclose no free space"),
    ],
)
def test_load_wall_file_errors_name_file_line_and_expectation(tmp_path: Path, text: str, match: str) -> None:
    p = _write(tmp_path, text)
    with pytest.raises(SwarmkitError, match=match) as info:
        A.load_wall_file(p)
    assert str(p) in str(info.value)


def test_closed_arenas_pass_the_enclosure_check(tmp_path: Path) -> None:
    for arena in (A.SQUARE20, A.SQUARE10, A.random_rooms(np.random.default_rng(11))):
        A.check_enclosed(arena)
    # A square with a free-standing stub inside it (like those of random arenas) is closed.
    p = _write(tmp_path, SQUARE_FILE + "0 -5 0 2\n")
    assert A.load_wall_file(p).n_walls == 5
    # A file loaded twice (unchanged) is parsed once; a changed file is read again.
    assert A.load_wall_file(p) is A.load_wall_file(p)
    p.write_text(SQUARE_FILE + "0 -5 0 1.5\n", encoding="utf-8")  # a new size: seen even at equal mtime
    assert A.load_wall_file(p).walls[-1, 3] == 1.5


def test_load_wall_file_missing_and_binary(tmp_path: Path) -> None:
    with pytest.raises(SwarmkitError, match="does not exist"):
        A.load_wall_file(tmp_path / "nope.txt")
    p = tmp_path / "bin.txt"
    p.write_bytes(b"\xff\xfe\x00\x01 0 0 1\n")
    with pytest.raises(SwarmkitError, match="cannot be read as UTF-8"):
        A.load_wall_file(p)


# --- make_arena


def test_make_arena_names_paths_and_errors(tmp_path: Path) -> None:
    rng = np.random.default_rng(0)
    assert A.make_arena("square20", rng) is A.SQUARE20
    assert A.make_arena("square10", rng) is A.SQUARE10
    r1 = A.make_arena("random", np.random.default_rng(7))
    assert r1 == A.random_rooms(np.random.default_rng(7))
    p = _write(tmp_path, SQUARE_FILE)
    assert A.make_arena(str(p), rng).n_walls == 4
    with pytest.raises(SwarmkitError, match="square20, square10, random or the path of a wall file"):
        A.make_arena("squre20", rng)
    with pytest.raises(SwarmkitError, match="does not exist"):
        A.make_arena(str(tmp_path / "missing.txt"), rng)
