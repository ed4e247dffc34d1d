"""Exact segment-versus-grid checks and corner-safe path shortcutting.

``supercover_cells`` returns every cell whose closed square a segment touches (a superset of
the strict supercover by a 1e-9-cell tolerance), so a segment that only grazes a blocked
cell's corner is rejected.
"""

from __future__ import annotations

import itertools

import numpy as np
from numpy.typing import NDArray

from finder.mapping.grid import GridSpec, IntArray
from finder.planning.costmap import Costmap

FloatArray = NDArray[np.float64]
_EPS = 1e-9


def _crossings(a: float, b: float) -> FloatArray:
    """Parameters t in (0, 1) where the coordinate a + t (b - a) is an integer."""
    if abs(b - a) < _EPS:
        return np.empty(0)
    lo, hi = sorted((a, b))
    ints = np.arange(np.ceil(lo), np.floor(hi) + 1.0)
    return (ints - a) / (b - a)


def _touched_cells(spec: GridSpec, p0_xy_m: FloatArray, p1_xy_m: FloatArray) -> tuple[IntArray, IntArray]:
    """Rows and cols (with repeats) of every cell whose closed square the segment touches."""
    res = spec.resolution_m
    u0 = (float(p0_xy_m[0]) - spec.origin_x_m) / res
    v0 = (float(p0_xy_m[1]) - spec.origin_y_m) / res
    u1 = (float(p1_xy_m[0]) - spec.origin_x_m) / res
    v1 = (float(p1_xy_m[1]) - spec.origin_y_m) / res
    t = np.sort(np.concatenate(([0.0, 1.0], _crossings(u0, u1), _crossings(v0, v1))))
    t = np.concatenate((t, 0.5 * (t[:-1] + t[1:])))  # crossing points and the interval midpoints
    u = u0 + t * (u1 - u0)
    v = v0 + t * (v1 - v0)
    c_lo, c_hi = np.floor(u - _EPS).astype(np.int64), np.floor(u + _EPS).astype(np.int64)
    r_lo, r_hi = np.floor(v - _EPS).astype(np.int64), np.floor(v + _EPS).astype(np.int64)
    rows = np.concatenate((r_lo, r_lo, r_hi, r_hi))
    cols = np.concatenate((c_lo, c_hi, c_lo, c_hi))
    return rows, cols


def supercover_cells(spec: GridSpec, p0_xy_m: FloatArray, p1_xy_m: FloatArray) -> tuple[IntArray, IntArray]:
    """(rows, cols), without repeats, of all cells touched by the closed segment p0-p1
    (may include off-grid cells)."""
    rows, cols = _touched_cells(spec, p0_xy_m, p1_xy_m)
    offset = 2  # keep the -1 border rows/cols non-negative for the linear key
    key = np.unique((rows + offset) * (spec.width_cells + 2 * offset) + (cols + offset))
    r, c = np.divmod(key, spec.width_cells + 2 * offset)
    return r - offset, c - offset


def segment_is_free(costmap: Costmap, p0_xy_m: FloatArray, p1_xy_m: FloatArray) -> bool:
    spec = costmap.spec
    rows, cols = _touched_cells(spec, p0_xy_m, p1_xy_m)
    h, w = spec.shape
    if rows.min() < 0 or cols.min() < 0 or rows.max() >= h or cols.max() >= w:
        return False
    return not bool(costmap.blocked[rows, cols].any())


def first_blocked_segment(costmap: Costmap, path_xy_m: FloatArray, start_index: int = 0) -> int | None:
    """Index i of the first segment (i, i+1) at or after ``start_index`` that touches a blocked cell."""
    for i in range(max(start_index, 0), len(path_xy_m) - 1):
        if not segment_is_free(costmap, path_xy_m[i], path_xy_m[i + 1]):
            return i
    return None


def densify(path_xy_m: FloatArray, step_m: float) -> FloatArray:
    """Insert points so that no segment is longer than ``step_m`` (end points kept)."""
    out = [path_xy_m[:1]]
    for a, b in itertools.pairwise(path_xy_m):
        n = max(1, int(np.ceil(np.hypot(*(b - a)) / step_m)))
        s = np.arange(1, n + 1)[:, None] / n
        out.append(a + s * (b - a))
    return np.concatenate(out, axis=0)


def shortcut_path(costmap: Costmap, path_xy_m: FloatArray) -> FloatArray:
    """Greedy string pulling: from each kept vertex, jump to the farthest vertex that stays visible
    while scanning forward. Every produced segment is supercover-checked, so no corner is cut."""
    if len(path_xy_m) <= 2:
        return path_xy_m.copy()
    kept = [0]
    i = 0
    last = len(path_xy_m) - 1
    while i < last:
        j = i + 1
        while j < last and segment_is_free(costmap, path_xy_m[i], path_xy_m[j + 1]):
            j += 1
        kept.append(j)
        i = j
    return path_xy_m[kept].copy()
