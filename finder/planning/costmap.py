"""The planning view of an occupancy grid: an inflated ``blocked`` mask plus obstacle clearance.

Inflation uses a Euclidean distance transform (``scipy.ndimage``): a cell is blocked when its
centre lies within ``inflation_radius_m`` of the centre of an occupied cell. Unknown cells are
free for exploration unless ``unknown_is_free`` is False.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from finder.errors import ConfigError
from finder.mapping.grid import GridSpec, IntArray, OccupancyGrid

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


@dataclass(frozen=True)
class CostmapConfig:
    occupied_threshold: int = 50  # cells with value >= this (0..100) are obstacles
    unknown_is_free: bool = True
    inflation_radius_m: float = 0.22  # TurtleBot2 body radius 0.176 m plus a margin

    def __post_init__(self) -> None:
        if not 0 < self.occupied_threshold <= 100:
            raise ConfigError(f"CostmapConfig.occupied_threshold must be in 1..100, got {self.occupied_threshold}")
        if not self.inflation_radius_m >= 0.0:
            raise ConfigError(f"CostmapConfig.inflation_radius_m must be >= 0, got {self.inflation_radius_m}")


@dataclass(frozen=True)
class Costmap:
    """``blocked``: not traversable by the robot centre. ``clearance_m``: distance from each cell
    centre to the nearest obstacle cell's boundary (0 inside obstacles; unknown is not an obstacle)."""

    spec: GridSpec
    blocked: BoolArray
    clearance_m: FloatArray
    config: CostmapConfig

    def blocked_at_cells(self, row: IntArray, col: IntArray) -> BoolArray:
        """Blocked lookup that treats cells outside the grid as blocked."""
        r = np.asarray(row)
        c = np.asarray(col)
        inside = self.spec.contains_cell(r, c)
        out = np.ones(r.shape, dtype=bool)
        out[inside] = self.blocked[r[inside], c[inside]]
        return out

    def clearance_at_xy(self, x_m: FloatArray, y_m: FloatArray) -> FloatArray:
        """Clearance at world points; 0 outside the grid."""
        r, c = self.spec.world_to_cell(x_m, y_m)
        inside = self.spec.contains_cell(r, c)
        out = np.zeros(r.shape, dtype=np.float64)
        out[inside] = self.clearance_m[r[inside], c[inside]]
        return out

    def is_free_xy(self, x_m: float, y_m: float) -> bool:
        r, c = self.spec.world_to_cell(x_m, y_m)
        return not bool(self.blocked_at_cells(r, c))


def build_costmap(grid: OccupancyGrid, config: CostmapConfig | None = None) -> Costmap:
    cfg = config or CostmapConfig()
    obstacles = grid.occupied(cfg.occupied_threshold)
    res = grid.spec.resolution_m
    if obstacles.any():
        centre_dist_m = ndimage.distance_transform_edt(~obstacles) * res
    else:
        centre_dist_m = np.full(grid.spec.shape, np.inf)
    blocked = obstacles | (centre_dist_m <= cfg.inflation_radius_m + 1e-9)
    if not cfg.unknown_is_free:
        blocked |= grid.unknown()
    clearance = np.maximum(centre_dist_m - 0.5 * res, 0.0)
    clearance[obstacles] = 0.0
    return Costmap(grid.spec, blocked, clearance.astype(np.float64), cfg)


def as_costmap(grid: OccupancyGrid | Costmap, config: CostmapConfig) -> Costmap:
    return grid if isinstance(grid, Costmap) else build_costmap(grid, config)
