"""Exact segment-versus-grid checks and corner-safe path shortcutting.

``supercover_cells`` returns every cell whose closed square a segment touches (a superset of
the strict supercover by a 1e-9-cell tolerance), so a segment that only grazes a blocked
cell's corner is rejected.
"""

from __future__ import annotations

import itertools

import numba
import numpy as np
from numpy.typing import NDArray

from finder.mapping.grid import GridSpec, IntArray
from finder.planning.costmap import Costmap

FloatArray = NDArray[np.float64]
_EPS = 1e-9


@numba.njit(cache=True)
def _crossings(a: float, b: float) -> FloatArray:
    """Parameters t in (0, 1) where the coordinate a + t (b - a) is an integer."""
    if abs(b - a) < _EPS:
        return np.empty(0)
    lo, hi = min(a, b), max(a, b)
    ints = np.arange(np.ceil(lo), np.floor(hi) + 1.0)
    return (ints - a) / (b - a)


@numba.njit(cache=True)
def _touched_uv(u0: float, v0: float, u1: float, v1: float) -> tuple[IntArray, IntArray]:
    """Rows and cols (with repeats) of every cell whose closed square the segment touches, the
    segment in cell units from the grid origin."""
    t = np.sort(np.concatenate((np.array([0.0, 1.0]), _crossings(u0, u1), _crossings(v0, v1))))
    t = np.concatenate((t, 0.5 * (t[:-1] + t[1:])))  # crossing points and the interval midpoints
    u = u0 + t * (u1 - u0)
    v = v0 + t * (v1 - v0)
    c_lo, c_hi = np.floor(u - _EPS).astype(np.int64), np.floor(u + _EPS).astype(np.int64)
    r_lo, r_hi = np.floor(v - _EPS).astype(np.int64), np.floor(v + _EPS).astype(np.int64)
    rows = np.concatenate((r_lo, r_lo, r_hi, r_hi))
    cols = np.concatenate((c_lo, c_hi, c_lo, c_hi))
    return rows, cols


@numba.njit(cache=True)
def _uv_free(blocked: NDArray[np.bool_], u0: float, v0: float, u1: float, v1: float) -> bool:
    rows, cols = _touched_uv(u0, v0, u1, v1)
    h, w = blocked.shape
    for k in range(rows.size):
        if rows[k] < 0 or cols[k] < 0 or rows[k] >= h or cols[k] >= w or blocked[rows[k], cols[k]]:
            return False
    return True


def _uv(spec: GridSpec, path_xy_m: FloatArray) -> FloatArray:
    """Points in cell units from the grid origin, (N, 2)."""
    p = np.asarray(path_xy_m, dtype=np.float64).reshape(-1, 2)
    res = spec.resolution_m
    return np.stack(((p[:, 0] - spec.origin_x_m) / res, (p[:, 1] - spec.origin_y_m) / res), axis=1)


def _touched_cells(spec: GridSpec, p0_xy_m: FloatArray, p1_xy_m: FloatArray) -> tuple[IntArray, IntArray]:
    """Rows and cols (with repeats) of every cell whose closed square the segment touches."""
    (u0, v0), (u1, v1) = _uv(spec, np.array([p0_xy_m[:2], p1_xy_m[:2]], dtype=np.float64))
    return _touched_uv(u0, v0, u1, v1)


def supercover_cells(spec: GridSpec, p0_xy_m: FloatArray, p1_xy_m: FloatArray) -> tuple[IntArray, IntArray]:
    """(rows, cols), without repeats, of all cells touched by the closed segment p0-p1
    (may include off-grid cells)."""
    rows, cols = _touched_cells(spec, p0_xy_m, p1_xy_m)
    offset = 2  # keep the -1 border rows/cols non-negative for the linear key
    key = np.unique((rows + offset) * (spec.width_cells + 2 * offset) + (cols + offset))
    r, c = np.divmod(key, spec.width_cells + 2 * offset)
    return r - offset, c - offset


def segment_is_free(costmap: Costmap, p0_xy_m: FloatArray, p1_xy_m: FloatArray) -> bool:
    (u0, v0), (u1, v1) = _uv(costmap.spec, np.array([p0_xy_m[:2], p1_xy_m[:2]], dtype=np.float64))
    return bool(_uv_free(costmap.blocked, u0, v0, u1, v1))


def first_blocked_segment(costmap: Costmap, path_xy_m: FloatArray, start_index: int = 0) -> int | None:
    """Index i of the first segment (i, i+1) at or after ``start_index`` that touches a blocked cell."""
    found = _first_blocked(costmap.blocked, _uv(costmap.spec, path_xy_m), max(start_index, 0))
    return None if found < 0 else int(found)


@numba.njit(cache=True)
def _first_blocked(blocked: NDArray[np.bool_], uv: FloatArray, start: int) -> int:
    for i in range(start, uv.shape[0] - 1):
        if not _uv_free(blocked, uv[i, 0], uv[i, 1], uv[i + 1, 0], uv[i + 1, 1]):
            return i
    return -1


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
    while scanning forward. Every produced segment is supercover-checked, so no corner is cut.
    Compiled with the segment checks: in Python it took ~5 ms a plan."""
    if len(path_xy_m) <= 2:
        return path_xy_m.copy()
    return path_xy_m[_shortcut(costmap.blocked, _uv(costmap.spec, path_xy_m))].copy()


@numba.njit(cache=True)
def _shortcut(blocked: NDArray[np.bool_], uv: FloatArray) -> IntArray:
    kept = [0]
    i = 0
    last = uv.shape[0] - 1
    while i < last:
        j = i + 1
        while j < last and _uv_free(blocked, uv[i, 0], uv[i, 1], uv[j + 1, 0], uv[j + 1, 1]):
            j += 1
        kept.append(j)
        i = j
    return np.array(kept, dtype=np.int64)
