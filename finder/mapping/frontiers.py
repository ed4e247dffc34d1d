"""Frontiers (paper Sec. IV-D): boundaries between explored free space and unknown space.

A frontier cell is a known-free cell with an unknown 4-neighbour. Unknown pockets smaller than
``min_unknown_pocket_cells`` that do not touch the map border are treated as explored first, so
specks the ray-cast missed make no frontiers. Frontier cells are grouped 8-connected; groups
below ``min_frontier_cells`` are dropped. Each frontier is represented by its midpoint (the
member cell nearest the group's centroid, so it lies on the boundary even when it bends) and
valued by the best unified score of the explored cells within ``value_radius_m`` of it, or with
``value_reduction="median"`` by the median of every cell within that radius, unseen cells
included, or with ``value_reduction="positive_median"`` by the median of the cells within that
radius that hold a value above 0, -1 when none does (VLFM's read-out of its value map, whose
unseen cells are 0 and left out). The map read is the caller's: :class:`finder.mapping.maps.FinderMaps`
passes the unified map, or with ``value_map="scene"`` the raw StO value map (VLFM's own map).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numba
import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from finder.errors import ConfigError
from finder.mapping.grid import GridSpec, IntArray
from finder.mapping.visibility import Window
from finder.types import Pose2D

BoolArray = NDArray[np.bool_]
_FOUR = np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]], dtype=bool)
_EIGHT = np.ones((3, 3), dtype=bool)
_REDUCTIONS = ("max", "median", "positive_median")


@dataclass(frozen=True)
class FrontierConfig:
    min_frontier_cells: int = 6  # 0.3 m at 5 cm
    min_unknown_pocket_cells: int = 12
    value_radius_m: float = 0.25
    value_reduction: Literal["max", "median", "positive_median"] = "max"
    value_map: Literal["unified", "scene"] = "unified"  # the map the read-out reads (FinderMaps.frontiers)

    def __post_init__(self) -> None:
        if self.min_frontier_cells < 1:
            raise ConfigError("FrontierConfig.min_frontier_cells must be >= 1")
        if self.min_unknown_pocket_cells < 0:
            raise ConfigError("FrontierConfig.min_unknown_pocket_cells must be >= 0")
        if self.value_radius_m < 0.0:
            raise ConfigError("FrontierConfig.value_radius_m must be >= 0")
        if self.value_reduction not in _REDUCTIONS:
            raise ConfigError(
                f"FrontierConfig.value_reduction must be one of {_REDUCTIONS}, got {self.value_reduction!r}"
            )
        if self.value_map not in ("unified", "scene"):
            raise ConfigError(f"FrontierConfig.value_map must be unified or scene, got {self.value_map!r}")


@dataclass(frozen=True)
class Frontier:
    """One connected frontier, represented by its midpoint (world metres)."""

    x_m: float
    y_m: float
    cells_rc: IntArray  # (N, 2) member cells as (row, col)
    value: float
    distance_m: float  # Euclidean, from the robot

    @property
    def size_cells(self) -> int:
        return int(self.cells_rc.shape[0])


def absorb_small_pockets(unknown: BoolArray, max_cells: int) -> BoolArray:
    """``unknown`` without its interior 4-connected components of fewer than ``max_cells`` cells."""
    if max_cells <= 0:
        return unknown
    labels, n = ndimage.label(unknown, structure=_FOUR)
    if n == 0:
        return unknown
    sizes = np.bincount(labels.ravel(), minlength=n + 1)
    border = np.unique(np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]]))
    small = sizes < max_cells
    small[border] = False
    small[0] = False
    return unknown & ~small[labels]


def frontier_cells(free: BoolArray, unknown: BoolArray) -> BoolArray:
    """Free cells with at least one unknown 4-neighbour (cells beyond the border do not count)."""
    near = np.zeros_like(unknown)
    near[1:, :] |= unknown[:-1, :]
    near[:-1, :] |= unknown[1:, :]
    near[:, 1:] |= unknown[:, :-1]
    near[:, :-1] |= unknown[:, 1:]
    return free & near


def find_frontiers(
    spec: GridSpec,
    free: BoolArray,
    unknown: BoolArray,
    unified: NDArray[np.float32],
    robot: Pose2D,
    config: FrontierConfig | None = None,
    explored_window: Window | None = None,
) -> list[Frontier]:
    """Frontiers sorted by value (highest first), ties broken by distance (nearest first).

    ``explored_window`` (every known cell lies inside it) restricts the work to that window
    plus a ring of unknown cells, which gives the same result as the whole map: one cell for the
    ``max`` read-out (it reads explored cells only), the value radius for the medians (their discs
    read unseen cells too).
    """
    cfg = config or FrontierConfig()
    if explored_window is not None:
        if explored_window.rows == 0 or explored_window.cols == 0:
            return []
        ring = 1
        if cfg.value_reduction != "max":
            ring = max(1, math.floor(spec.meters_to_cells(cfg.value_radius_m)))
        r0, c0 = max(0, explored_window.row0 - ring), max(0, explored_window.col0 - ring)
        r1 = min(spec.height_cells, explored_window.row0 + explored_window.rows + ring)
        c1 = min(spec.width_cells, explored_window.col0 + explored_window.cols + ring)
        sub = spec.subgrid(r0, c0, r1 - r0, c1 - c0)
        local = find_frontiers(
            sub, free[r0:r1, c0:c1], unknown[r0:r1, c0:c1], unified[r0:r1, c0:c1], robot, cfg
        )
        return [_shift(f, r0, c0) for f in local]
    unknown = absorb_small_pockets(unknown, cfg.min_unknown_pocket_cells)
    labels, n = ndimage.label(frontier_cells(free, unknown), structure=_EIGHT)
    if n == 0:
        return []
    radius_cells = math.floor(spec.meters_to_cells(cfg.value_radius_m))
    groups = _frontier_groups(labels, n, cfg.min_frontier_cells, unified, ~unknown, radius_cells,
                              _REDUCTIONS.index(cfg.value_reduction))
    cells, starts, midpoints, values = groups
    found: list[Frontier] = []
    for k in range(midpoints.shape[0]):
        x, y = spec.cell_to_world(midpoints[k, 0], midpoints[k, 1])
        dist = math.hypot(float(x) - robot.x_m, float(y) - robot.y_m)
        found.append(Frontier(float(x), float(y), cells[starts[k] : starts[k + 1]], float(values[k]), dist))
    found.sort(key=lambda f: (-f.value, f.distance_m))
    return found


@numba.njit(cache=True)
def _frontier_groups(
    labels: NDArray[np.int32], n: int, min_cells: int, unified: NDArray[np.float32], explored: BoolArray,
    radius_cells: int, reduction: int,
) -> tuple[IntArray, IntArray, IntArray, NDArray[np.float32]]:
    """Per label 1..n with at least ``min_cells`` cells, in label order: its cells (row-major, as
    rows of ``cells[starts[k]:starts[k + 1]]``), its midpoint (the cell nearest the centroid, the
    first in row-major order on a tie) and its value (the best unified score of the explored cells
    within ``radius_cells`` of the midpoint, else the midpoint's own; with ``reduction`` 1, the median
    of every cell within the radius; with 2, the median of those above 0, -1 when none is).
    Compiled: per-group numpy calls took ~1.2 ms a decision step."""
    h, w = labels.shape
    count = np.zeros(n + 1, np.int64)
    sum_r = np.zeros(n + 1)
    sum_c = np.zeros(n + 1)
    for r in range(h):
        for c in range(w):
            lab = labels[r, c]
            if lab > 0:
                count[lab] += 1
                sum_r[lab] += r
                sum_c[lab] += c
    kept = np.zeros(n + 1, np.int64)  # index among the kept groups + 1, 0 if dropped
    n_kept = 0
    for lab in range(1, n + 1):
        if count[lab] >= min_cells:
            n_kept += 1
            kept[lab] = n_kept
    starts = np.zeros(n_kept + 1, np.int64)
    for lab in range(1, n + 1):
        if kept[lab] > 0:
            starts[kept[lab]] = starts[kept[lab] - 1] + count[lab]
    cells = np.empty((starts[n_kept], 2), np.int64)
    filled = starts[:-1].copy()
    best = np.full(n_kept, np.inf)
    midpoints = np.zeros((n_kept, 2), np.int64)
    for r in range(h):
        for c in range(w):
            k = kept[labels[r, c]] - 1
            if labels[r, c] > 0 and k >= 0:
                cells[filled[k], 0], cells[filled[k], 1] = r, c
                filled[k] += 1
                lab = labels[r, c]
                d = (r - sum_r[lab] / count[lab]) ** 2 + (c - sum_c[lab] / count[lab]) ** 2
                if d < best[k]:
                    best[k] = d
                    midpoints[k, 0], midpoints[k, 1] = r, c
    values = np.empty(n_kept, np.float32)
    disc = np.empty((2 * radius_cells + 1) ** 2, np.float32)
    for k in range(n_kept):
        row, col = midpoints[k, 0], midpoints[k, 1]
        if reduction > 0:
            m = 0
            for r in range(max(0, row - radius_cells), min(h, row + radius_cells + 1)):
                for c in range(max(0, col - radius_cells), min(w, col + radius_cells + 1)):
                    inside = (r - row) ** 2 + (c - col) ** 2 <= radius_cells * radius_cells
                    if inside and (reduction == 1 or unified[r, c] > 0.0):
                        disc[m] = unified[r, c]
                        m += 1
            values[k] = np.median(disc[:m]) if m > 0 else np.float32(-1.0)
            continue
        found, top = False, np.float32(0.0)
        for r in range(max(0, row - radius_cells), min(h, row + radius_cells + 1)):
            for c in range(max(0, col - radius_cells), min(w, col + radius_cells + 1)):
                if (r - row) ** 2 + (c - col) ** 2 <= radius_cells * radius_cells and explored[r, c]:
                    if not found or unified[r, c] > top:
                        top = unified[r, c]
                    found = True
        values[k] = top if found else unified[row, col]
    return cells, starts, midpoints, values


def _shift(f: Frontier, row0: int, col0: int) -> Frontier:
    cells = f.cells_rc + np.array([row0, col0], dtype=np.int64)
    return Frontier(f.x_m, f.y_m, cells, f.value, f.distance_m)
