"""The wall grid: per cell of a uniform grid over an arena, the walls that a short segment starting there
can touch.

The kernels test a robot's look-ahead and its probes against the walls listed for the robot's cell only
(:func:`swarmkit.sim.kernels.seg_hits_cell`), which makes wall tests independent of the arena's size for
the many robot-steps far from any wall. Built once per distinct arena by :class:`swarmkit.sim.engine.Batch`.
"""

from __future__ import annotations

import math

import numpy as np

from swarmkit.sim import kernels as K


def _segment_distances(px: np.ndarray, py: np.ndarray, walls: np.ndarray) -> np.ndarray:
    """Distances (len(px), n_walls) from points to wall segments."""
    x0, y0, x1, y1 = (walls[:, k][None, :] for k in range(4))
    dx = x1 - x0
    dy = y1 - y0
    ll = dx * dx + dy * dy
    qx = px[:, None] - x0
    qy = py[:, None] - y0
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.where(ll > 0, (qx * dx + qy * dy) / np.where(ll > 0, ll, 1.0), 0.0)
    t = np.clip(t, 0.0, 1.0)
    return np.hypot(qx - t * dx, qy - t * dy)


def wall_grid(walls: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A uniform grid over the walls' bounding box listing, per cell, every wall within reach of the cell.

    Why: most robot-steps happen far from any wall; a segment of length <= WALL_CHECK_RADIUS that starts in a
    cell can only touch walls within that distance of the cell, so the kernels test those walls only
    (an exact restriction: results are identical to testing all walls). Returns (meta, cell_ptr, cell_idx).
    """
    meta = np.zeros(K.NG)
    meta[K.G_RCHECK2] = K.WALL_CHECK_RADIUS**2
    if len(walls) == 0:
        meta[K.G_INVH] = 1.0
        return meta, np.zeros(1, np.int32), np.zeros(0, np.int32)
    xmin = float(min(walls[:, 0].min(), walls[:, 2].min()))
    xmax = float(max(walls[:, 0].max(), walls[:, 2].max()))
    ymin = float(min(walls[:, 1].min(), walls[:, 3].min()))
    ymax = float(max(walls[:, 1].max(), walls[:, 3].max()))
    cell = max(1.0, math.sqrt((xmax - xmin + 2) * (ymax - ymin + 2) / 250_000.0))
    xmin -= cell
    ymin -= cell
    nx = int(math.ceil((xmax + cell - xmin) / cell))
    ny = int(math.ceil((ymax + cell - ymin) / cell))
    cx = xmin + (np.arange(nx) + 0.5) * cell
    cy = ymin + (np.arange(ny) + 0.5) * cell
    gx, gy = np.meshgrid(cx, cy)  # cell index = iy * nx + ix
    dist = _segment_distances(gx.ravel(), gy.ravel(), walls)
    near = dist <= K.WALL_CHECK_RADIUS + cell * math.sqrt(0.5) + 1e-6
    cell_ptr = np.zeros(nx * ny + 1, np.int32)
    np.cumsum(near.sum(axis=1), out=cell_ptr[1:])
    cell_idx = np.nonzero(near)[1].astype(np.int32)  # row-major: walls of cell 0, then cell 1, ...
    meta[K.G_X0] = xmin
    meta[K.G_Y0] = ymin
    meta[K.G_INVH] = 1.0 / cell
    meta[K.G_NX] = nx
    meta[K.G_NY] = ny
    return meta, cell_ptr, cell_idx
