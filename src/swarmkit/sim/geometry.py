"""Wall geometry shared by the engine's kernels and the arena code (compiled with numba).

Walls are a float64 array of shape ``(n_walls, 4)``, one segment ``(x0, y0, x1, y1)`` per row, in agent
coordinates (metres). Segment intersection is exact floating point: the original truncated the cross product
to an integer, which gave short walls a "colinear" halo of up to 1 m (a fidelity row).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

# Directions of the rays of the free-space test: not axis-aligned, so a ray through a rectilinear arena
# never runs along a wall or through an endpoint except on a set of measure zero.
_RAY_ANGLES = np.array([0.4636476, 2.0344439, 3.6052403, 5.1760366, 1.1071487])


@nb.njit(cache=True, inline="always")
def _orient(px: float, py: float, qx: float, qy: float, rx: float, ry: float) -> int:
    c = (qy - py) * (rx - qx) - (qx - px) * (ry - qy)
    if c > 0.0:
        return 1
    if c < 0.0:
        return 2
    return 0


@nb.njit(cache=True, inline="always")
def _on_segment(px: float, py: float, qx: float, qy: float, rx: float, ry: float) -> bool:
    """Whether q lies within the bounding box of segment pr (q colinear with it)."""
    return min(px, rx) <= qx <= max(px, rx) and min(py, ry) <= qy <= max(py, ry)


@nb.njit(cache=True)
def segments_intersect(
    p1x: float, p1y: float, q1x: float, q1y: float, p2x: float, p2y: float, q2x: float, q2y: float
) -> bool:
    """Whether closed segments p1-q1 and p2-q2 intersect (touching counts)."""
    o1 = _orient(p1x, p1y, q1x, q1y, p2x, p2y)
    o2 = _orient(p1x, p1y, q1x, q1y, q2x, q2y)
    o3 = _orient(p2x, p2y, q2x, q2y, p1x, p1y)
    o4 = _orient(p2x, p2y, q2x, q2y, q1x, q1y)
    if o1 != o2 and o3 != o4:
        return True
    if o1 == 0 and _on_segment(p1x, p1y, p2x, p2y, q1x, q1y):
        return True
    if o2 == 0 and _on_segment(p1x, p1y, q2x, q2y, q1x, q1y):
        return True
    if o3 == 0 and _on_segment(p2x, p2y, p1x, p1y, q2x, q2y):
        return True
    if o4 == 0 and _on_segment(p2x, p2y, q1x, q1y, q2x, q2y):
        return True
    return False


@nb.njit(cache=True)
def hits_wall(px: float, py: float, qx: float, qy: float, walls: np.ndarray, n_walls: int) -> bool:
    """Whether segment p-q intersects any of the first ``n_walls`` walls."""
    for w in range(n_walls):
        if segments_intersect(px, py, qx, qy, walls[w, 0], walls[w, 1], walls[w, 2], walls[w, 3]):
            return True
    return False


@nb.njit(cache=True)
def count_crossings(px: float, py: float, qx: float, qy: float, walls: np.ndarray, n_walls: int) -> int:
    """Number of the first ``n_walls`` walls that segment p-q intersects."""
    n = 0
    for w in range(n_walls):
        if segments_intersect(px, py, qx, qy, walls[w, 0], walls[w, 1], walls[w, 2], walls[w, 3]):
            n += 1
    return n


@nb.njit(cache=True)
def in_free_space(x: float, y: float, walls: np.ndarray, n_walls: int, reach: float) -> bool:
    """Even-odd test: whether (x, y) lies inside the region the walls enclose.

    Casts five rays of length ``reach`` (longer than the arena's diameter) in fixed, non-axis-aligned
    directions and counts wall crossings; the point is inside when a majority of the counts are odd. The vote
    keeps a free-standing stub wall (common in random arenas) from flipping the answer on its own.
    """
    odd = 0
    for k in range(_RAY_ANGLES.shape[0]):
        ex = x + reach * math.cos(_RAY_ANGLES[k])
        ey = y + reach * math.sin(_RAY_ANGLES[k])
        if count_crossings(x, y, ex, ey, walls, n_walls) % 2 == 1:
            odd += 1
    return 2 * odd > _RAY_ANGLES.shape[0]
