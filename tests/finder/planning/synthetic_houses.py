"""Synthetic multi-room occupancy grids for planner tests (until the world generator lands).

A rectangular house is split recursively into rooms by walls 1-3 cells thick, each wall with
one door gap 0.8-1.0 m wide; a few box obstacles (furniture) are scattered in. Seeded.
"""

from __future__ import annotations

import numpy as np

from finder.mapping.grid import OCCUPIED, GridSpec, OccupancyGrid


def _split(occ: np.ndarray, r0: int, r1: int, c0: int, c1: int, rng: np.random.Generator, res: float) -> None:
    min_room = round(2.5 / res)
    h, w = r1 - r0, c1 - c0
    vertical = w >= h
    span = w if vertical else h
    if span < 2 * min_room + 4:
        return
    thick = int(rng.integers(1, 4))
    cut = int(rng.integers(min_room, span - min_room - thick + 1))
    door = round(rng.uniform(0.8, 1.0) / res)
    other = h if vertical else w
    if other <= door + 4:
        return
    d0 = int(rng.integers(1, other - door - 1))
    if vertical:
        c = c0 + cut
        occ[r0:r1, c : c + thick] = True
        occ[r0 + d0 : r0 + d0 + door, c : c + thick] = False
        _split(occ, r0, r1, c0, c, rng, res)
        _split(occ, r0, r1, c + thick, c1, rng, res)
    else:
        r = r0 + cut
        occ[r : r + thick, c0:c1] = True
        occ[r : r + thick, c0 + d0 : c0 + d0 + door] = False
        _split(occ, r0, r, c0, c1, rng, res)
        _split(occ, r + thick, r1, c0, c1, rng, res)


def make_house(rng: np.random.Generator, size_m: float = 10.0, res: float = 0.05, furniture: int = 4) -> OccupancyGrid:
    spec = GridSpec.centered(size_m, size_m, res)
    occ = np.zeros(spec.shape, dtype=bool)
    occ[:2, :] = occ[-2:, :] = occ[:, :2] = occ[:, -2:] = True
    _split(occ, 2, spec.height_cells - 2, 2, spec.width_cells - 2, rng, res)
    for _ in range(furniture):
        hh, ww = (int(v) for v in rng.integers(4, 16, size=2))
        r = int(rng.integers(2, spec.height_cells - hh - 2))
        c = int(rng.integers(2, spec.width_cells - ww - 2))
        occ[r : r + hh, c : c + ww] = True
    data = np.where(occ, OCCUPIED, 0).astype(np.int8)
    return OccupancyGrid(spec, data)


def segment_touches_blocked(blocked: np.ndarray, spec: GridSpec, p0: np.ndarray, p1: np.ndarray) -> bool:
    """Independent exact check (Liang-Barsky slab test of the segment against every blocked cell
    in its bounding box, cells as closed squares); off-grid counts as blocked."""
    res = spec.resolution_m
    lo = np.minimum(p0, p1)
    hi = np.maximum(p0, p1)
    if lo[0] < spec.origin_x_m or lo[1] < spec.origin_y_m or hi[0] > spec.max_x_m or hi[1] > spec.max_y_m:
        return True
    c_lo, r_lo = int((lo[0] - spec.origin_x_m) // res), int((lo[1] - spec.origin_y_m) // res)
    c_hi, r_hi = int((hi[0] - spec.origin_x_m) // res), int((hi[1] - spec.origin_y_m) // res)
    rows, cols = np.nonzero(blocked[r_lo : r_hi + 1, c_lo : c_hi + 1])
    if len(rows) == 0:
        return False
    x0 = spec.origin_x_m + (cols + c_lo) * res
    y0 = spec.origin_y_m + (rows + r_lo) * res
    d = p1 - p0
    t_enter = np.zeros(len(rows))
    t_exit = np.ones(len(rows))
    for axis, box_lo in ((0, x0), (1, y0)):
        if d[axis] == 0.0:
            inside = (p0[axis] >= box_lo) & (p0[axis] <= box_lo + res)
            t_exit = np.where(inside, t_exit, -1.0)
            continue
        ta = (box_lo - p0[axis]) / d[axis]
        tb = (box_lo + res - p0[axis]) / d[axis]
        t_enter = np.maximum(t_enter, np.minimum(ta, tb))
        t_exit = np.minimum(t_exit, np.maximum(ta, tb))
    return bool(np.any(t_enter <= t_exit))


def random_free_point(rng: np.random.Generator, free: np.ndarray, spec: GridSpec) -> tuple[float, float]:
    rows, cols = np.nonzero(free)
    i = int(rng.integers(len(rows)))
    x, y = spec.cell_to_world(rows[i], cols[i])
    return float(x) + float(rng.uniform(-0.4, 0.4)) * spec.resolution_m, float(y) + float(
        rng.uniform(-0.4, 0.4)
    ) * spec.resolution_m
