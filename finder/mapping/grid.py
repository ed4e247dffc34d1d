"""The one place that converts world x/y (metres) <-> grid row/col.

Row 0 is the cell at the grid's origin (minimum x/y corner); rows grow with +y and columns
with +x, as in ``nav_msgs/OccupancyGrid`` (row-major, origin = the pose of cell (0, 0)'s
corner). Cell (r, c) covers x in [origin_x + c*res, origin_x + (c+1)*res), same for y.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

IntArray = NDArray[np.int64]
FloatArray = NDArray[np.float64]

# OccupancyGrid cell values.
UNKNOWN = -1
FREE = 0
OCCUPIED = 100


def in_cells(flat_index: IntArray, cells: IntArray, n_cells: int) -> NDArray[np.bool_]:
    """``np.isin(flat_index, cells)`` for flat indices of a grid of ``n_cells`` cells, by marking
    the cells instead of sorting (a tenth of the time for the thousands a frame sees)."""
    marked = np.zeros(n_cells, dtype=bool)
    marked[cells] = True
    return marked[flat_index]


@dataclass(frozen=True)
class GridSpec:
    """Geometry of a 2D grid: origin corner in metres, cell size, and shape."""

    origin_x_m: float
    origin_y_m: float
    resolution_m: float
    height_cells: int  # rows, along +y
    width_cells: int  # columns, along +x

    def __post_init__(self) -> None:
        if not self.resolution_m > 0.0:
            raise ValueError(f"resolution_m must be positive, got {self.resolution_m}")
        if self.height_cells <= 0 or self.width_cells <= 0:
            raise ValueError(f"grid shape must be positive, got {self.shape}")

    @classmethod
    def from_bounds(
        cls, min_x_m: float, min_y_m: float, max_x_m: float, max_y_m: float, resolution_m: float = 0.05
    ) -> GridSpec:
        """Smallest grid at ``resolution_m`` covering the rectangle."""
        width = max(1, math.ceil((max_x_m - min_x_m) / resolution_m - 1e-9))
        height = max(1, math.ceil((max_y_m - min_y_m) / resolution_m - 1e-9))
        return cls(min_x_m, min_y_m, resolution_m, height, width)

    @classmethod
    def centered(cls, size_x_m: float, size_y_m: float, resolution_m: float = 0.05) -> GridSpec:
        return cls.from_bounds(-size_x_m / 2.0, -size_y_m / 2.0, size_x_m / 2.0, size_y_m / 2.0, resolution_m)

    @property
    def shape(self) -> tuple[int, int]:
        return (self.height_cells, self.width_cells)

    @property
    def max_x_m(self) -> float:
        return self.origin_x_m + self.width_cells * self.resolution_m

    @property
    def max_y_m(self) -> float:
        return self.origin_y_m + self.height_cells * self.resolution_m

    def world_to_cell(self, x_m: FloatArray | float, y_m: FloatArray | float) -> tuple[IntArray, IntArray]:
        """World coordinates -> (row, col) of the containing cell (may lie outside the grid)."""
        col = np.floor((np.asarray(x_m, dtype=np.float64) - self.origin_x_m) / self.resolution_m)
        row = np.floor((np.asarray(y_m, dtype=np.float64) - self.origin_y_m) / self.resolution_m)
        return row.astype(np.int64), col.astype(np.int64)

    def cell_to_world(self, row: IntArray | int, col: IntArray | int) -> tuple[FloatArray, FloatArray]:
        """(row, col) -> world coordinates of the cell centre."""
        x = self.origin_x_m + (np.asarray(col, dtype=np.float64) + 0.5) * self.resolution_m
        y = self.origin_y_m + (np.asarray(row, dtype=np.float64) + 0.5) * self.resolution_m
        return x, y

    def corner_to_world(self, row: int, col: int) -> tuple[float, float]:
        """World coordinates of the grid corner (row, col): the minimum x/y corner of cell (row, col)."""
        return (self.origin_x_m + col * self.resolution_m, self.origin_y_m + row * self.resolution_m)

    def contains_cell(self, row: IntArray | int, col: IntArray | int) -> NDArray[np.bool_]:
        r = np.asarray(row)
        c = np.asarray(col)
        return (r >= 0) & (r < self.height_cells) & (c >= 0) & (c < self.width_cells)

    def contains_world(self, x_m: FloatArray | float, y_m: FloatArray | float) -> NDArray[np.bool_]:
        return self.contains_cell(*self.world_to_cell(x_m, y_m))

    def meters_to_cells(self, distance_m: float) -> float:
        return distance_m / self.resolution_m

    def clipped_window(self, x0_m: float, y0_m: float, x1_m: float, y1_m: float) -> tuple[slice, slice]:
        """(rows, cols) slices of the cells covering the rectangle [x0, x1] x [y0, y1], clipped to the
        grid (empty slices when it lies outside)."""
        r0, c0 = (int(v) for v in self.world_to_cell(x0_m, y0_m))
        r1, c1 = (int(v) + 1 for v in self.world_to_cell(x1_m, y1_m))
        r0, c0 = min(max(r0, 0), self.height_cells), min(max(c0, 0), self.width_cells)
        r1, c1 = max(min(r1, self.height_cells), r0), max(min(c1, self.width_cells), c0)
        return slice(r0, r1), slice(c0, c1)

    def disc_cells(self, x_m: float, y_m: float, radius_m: float) -> tuple[IntArray, IntArray]:
        """Rows and columns of the cells whose centres lie within ``radius_m`` of (x, y)."""
        rows, cols = np.mgrid[self.clipped_window(x_m - radius_m, y_m - radius_m, x_m + radius_m, y_m + radius_m)]
        x, y = self.cell_to_world(rows, cols)
        near = np.hypot(x - x_m, y - y_m) <= radius_m
        return rows[near].astype(np.int64), cols[near].astype(np.int64)

    def subgrid(self, row0: int, col0: int, rows: int, cols: int) -> GridSpec:
        """The grid of the cells [row0, row0 + rows) x [col0, col0 + cols) of this one."""
        return GridSpec(
            self.origin_x_m + col0 * self.resolution_m,
            self.origin_y_m + row0 * self.resolution_m,
            self.resolution_m,
            rows,
            cols,
        )


@dataclass(frozen=True)
class OccupancyGrid:
    """An int8 grid with ``nav_msgs/OccupancyGrid`` semantics: -1 unknown, 0..100 occupied probability."""

    spec: GridSpec
    data: NDArray[np.int8]

    def __post_init__(self) -> None:
        if self.data.shape != self.spec.shape:
            raise ValueError(f"grid data shape {self.data.shape} != spec shape {self.spec.shape}")
        if self.data.dtype != np.int8:
            raise ValueError(f"grid data must be int8, got {self.data.dtype}")

    def occupied(self, threshold: int = 50) -> NDArray[np.bool_]:
        return self.data >= threshold

    def free(self, threshold: int = 50) -> NDArray[np.bool_]:
        return (self.data >= 0) & (self.data < threshold)

    def unknown(self) -> NDArray[np.bool_]:
        return self.data < 0
