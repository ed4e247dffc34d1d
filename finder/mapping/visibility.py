"""What the camera saw this frame: a polar ray-cast of the FOV over a local grid window.

Every depth point falls in one of ``n_bearing_bins`` horizontal bearing bins across the FOV.
A bin's visible range is the distance to its nearest obstacle point, else to the farthest
distance its rays prove empty (optionally the max range if it holds invalid "no return" pixels).
With an obstacle band top, a ray to a point above the band proves the ground cells empty only
until it climbs out of the band: a far wall seen over a low armchair says nothing about the
armchair, which the Kinect cannot see once it is closer than its 0.8 m minimum range. A grid cell
is seen when its centre's bearing lies inside the FOV and its distance is below its bin's
visible range: everything behind the first obstacle stays unseen (occlusion by depth).

The cone confidence of a seen cell is cos^2(theta / (FOV/2) * pi/2), theta its bearing from the
optical axis (paper Sec. IV-C, after VLFM): 1 on the axis, 0 at the FOV edge.

A bin holding ``blind_min_pixels`` pixels with no return whose rays meet the floor inside the
valid range has something nearer than the minimum range: its cells up to that range are reported
as ``blind_flat_index``. The occupancy map takes the never-observed ones as likely obstacles until
it sees them from farther away, and does not clear those it holds occupied: lower rays reaching
the floor beyond may pass under what it saw, such as a coffee table's top.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numba
import numpy as np
from numpy.typing import NDArray

from finder.errors import ConfigError
from finder.geometry import FloatArray, wrap_angle
from finder.mapping.grid import GridSpec, IntArray, in_cells
from finder.mapping.projection import ProjectedDepth


@dataclass(frozen=True)
class VisibilityConfig:
    n_bearing_bins: int = 120  # ~0.48 deg bins over a 57 deg FOV: < 5 cm arc at 5 m
    clear_invalid_to_max_range: bool = False  # Kinect "no return" pixels: far free space or not
    range_margin_m: float = 0.03  # a cell is seen only if its centre is this much before the hit
    blind_min_pixels: int = 2  # 0 ignores the blind-zone evidence

    def __post_init__(self) -> None:
        if self.n_bearing_bins < 1:
            raise ConfigError(f"VisibilityConfig.n_bearing_bins must be >= 1, got {self.n_bearing_bins}")
        if self.range_margin_m < 0.0:
            raise ConfigError(f"VisibilityConfig.range_margin_m must be >= 0, got {self.range_margin_m}")


@dataclass(frozen=True)
class Window:
    """A rectangle of grid cells: rows [row0, row0 + rows), cols [col0, col0 + cols)."""

    row0: int
    col0: int
    rows: int
    cols: int

    @classmethod
    def around(cls, spec: GridSpec, x_m: float, y_m: float, radius_m: float) -> Window:
        """The window of cells within ``radius_m`` (a square) of a point, clipped to the grid."""
        r, c = spec.world_to_cell(x_m, y_m)
        half = math.ceil(radius_m / spec.resolution_m) + 1
        r0, c0 = max(0, int(r) - half), max(0, int(c) - half)
        r1, c1 = min(spec.height_cells, int(r) + half + 1), min(spec.width_cells, int(c) + half + 1)
        return cls(r0, c0, max(0, r1 - r0), max(0, c1 - c0))

    def cell_centres(self, spec: GridSpec) -> tuple[FloatArray, FloatArray]:
        """(x of each column, y of each row) of the window's cell centres."""
        x, _ = spec.cell_to_world(0, np.arange(self.col0, self.col0 + self.cols))
        _, y = spec.cell_to_world(np.arange(self.row0, self.row0 + self.rows), 0)
        return x, y


@dataclass(frozen=True)
class Visibility:
    """Cells seen this frame, as flat indices into the full grid, with their cone confidence."""

    window: Window
    flat_index: IntArray  # (n,) row * width + col
    cone: NDArray[np.float32]  # (n,) in [0, 1]
    hit_flat_index: IntArray  # cells holding enough obstacle points this frame (seen, cone 0)
    blind_flat_index: IntArray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))  # seen or not


def cone_weight(bearing_rad: FloatArray, hfov_rad: float) -> FloatArray:
    """cos^2(theta / (FOV/2) * pi/2) inside the FOV, 0 outside."""
    ratio = np.abs(bearing_rad) / (hfov_rad / 2.0)
    return np.where(ratio <= 1.0, np.cos(np.minimum(ratio, 1.0) * (np.pi / 2.0)) ** 2, 0.0)


def bin_ranges(
    proj: ProjectedDepth, obstacle: NDArray[np.bool_], config: VisibilityConfig, band_top_z_m: float | None = None
) -> tuple[FloatArray, float]:
    """Visible horizontal range of each bearing bin, and the bin width in radians."""
    n = config.n_bearing_bins
    width = proj.hfov_rad / n
    bins = bearing_bin(proj.bearing_rad, proj.hfov_rad, n)
    seen = _max_per_bin(np.zeros(n), bins, _proven_empty_m(proj, band_top_z_m))
    if config.clear_invalid_to_max_range and proj.invalid_bearings_rad.size:
        seen[bearing_bin(proj.invalid_bearings_rad, proj.hfov_rad, n)] = proj.max_range_m
    blocked = _min_per_bin(np.full(n, np.inf), bins[obstacle], proj.range_xy_m[obstacle])
    return np.minimum(np.minimum(seen, blocked), proj.max_range_m), width


# np.maximum.at and np.minimum.at, compiled (the two took ~0.3 ms a frame).
@numba.njit(cache=True)
def _max_per_bin(out: FloatArray, bins: IntArray, values: FloatArray) -> FloatArray:
    for k in range(bins.size):
        out[bins[k]] = np.maximum(out[bins[k]], values[k])
    return out


@numba.njit(cache=True)
def _min_per_bin(out: FloatArray, bins: IntArray, values: FloatArray) -> FloatArray:
    for k in range(bins.size):
        out[bins[k]] = np.minimum(out[bins[k]], values[k])
    return out


def _proven_empty_m(proj: ProjectedDepth, band_top_z_m: float | None) -> FloatArray:
    """Per point: the horizontal distance up to which its ray runs through the obstacle band."""
    reach = proj.range_xy_m
    h = proj.camera_z_m
    if band_top_z_m is None or h >= band_top_z_m:
        return reach
    z = proj.points_world[:, 2]
    exit_fraction = (band_top_z_m - h) / np.maximum(z - h, 1e-9)
    return np.where(z > band_top_z_m, reach * exit_fraction, reach)


def bearing_bin(bearing_rad: FloatArray, hfov_rad: float, n: int) -> IntArray:
    """Which of ``n`` equal bearing bins across the FOV each bearing falls in (clipped to the FOV)."""
    b = np.floor((bearing_rad + hfov_rad / 2.0) / (hfov_rad / n)).astype(np.int64)
    return np.clip(b, 0, n - 1)


def polar_cells(spec: GridSpec, window: Window, proj: ProjectedDepth) -> tuple[FloatArray, FloatArray]:
    """Range (m) and bearing from the camera's heading (rad, counter-clockwise, in [-pi, pi)) of every
    cell centre of ``window``, as (rows, cols) arrays."""
    xs, ys = window.cell_centres(spec)
    dx = xs[None, :] - proj.camera_x_m
    dy = ys[:, None] - proj.camera_y_m
    bearing = (np.arctan2(dy, dx) - proj.camera_yaw_rad + np.pi) % (2.0 * np.pi) - np.pi
    return np.hypot(dx, dy), bearing


def compute_visibility(
    spec: GridSpec,
    proj: ProjectedDepth,
    obstacle: NDArray[np.bool_],
    hit_flat_index: IntArray,
    config: VisibilityConfig,
    band_top_z_m: float | None = None,
) -> Visibility:
    """Ray-cast the FOV over the window around the camera (see the module docstring)."""
    window = Window.around(spec, proj.camera_x_m, proj.camera_y_m, proj.max_range_m)
    ranges, _ = bin_ranges(proj, obstacle, config, band_top_z_m)
    result_window, window = window, _fov_part(spec, window, proj)
    r, bearing = polar_cells(spec, window, proj)
    in_fov = np.abs(bearing) <= proj.hfov_rad / 2.0
    bins = bearing_bin(bearing, proj.hfov_rad, config.n_bearing_bins)
    seen = in_fov & (r < ranges[bins] - config.range_margin_m)
    rr, cc = np.nonzero(seen)
    flat = (rr + window.row0) * spec.width_cells + (cc + window.col0)
    cone = cone_weight(bearing[rr, cc], proj.hfov_rad).astype(np.float32)
    cone[in_cells(flat, hit_flat_index, spec.height_cells * spec.width_cells)] = 0.0
    blind = _blind_cells(spec, window, proj, config, in_fov, bins, r)
    return Visibility(result_window, flat.astype(np.int64), cone, hit_flat_index, blind)


def _fov_part(spec: GridSpec, window: Window, proj: ProjectedDepth) -> Window:
    """The part of ``window`` round the FOV's sector (max range), one cell wider: every cell whose
    centre the camera can see lies in it, and the ray-cast over it costs about a quarter."""
    half = proj.hfov_rad / 2.0
    yaw = proj.camera_yaw_rad
    angles = [yaw - half, yaw + half]
    angles += [k * math.pi / 2.0 for k in range(-4, 5) if abs(wrap_angle(k * math.pi / 2.0 - yaw)) < half]
    xs = [proj.camera_x_m] + [proj.camera_x_m + proj.max_range_m * math.cos(a) for a in angles]
    ys = [proj.camera_y_m] + [proj.camera_y_m + proj.max_range_m * math.sin(a) for a in angles]
    (r0, r1), (c0, c1) = spec.world_to_cell(np.array([min(xs), max(xs)]), np.array([min(ys), max(ys)]))
    row0, col0 = max(window.row0, int(r0) - 1), max(window.col0, int(c0) - 1)
    row1 = min(window.row0 + window.rows, int(r1) + 2)
    col1 = min(window.col0 + window.cols, int(c1) + 2)
    return Window(row0, col0, max(0, row1 - row0), max(0, col1 - col0))



def _blind_cells(
    spec: GridSpec,
    window: Window,
    proj: ProjectedDepth,
    config: VisibilityConfig,
    in_fov: NDArray[np.bool_],
    bins: IntArray,
    r: FloatArray,
) -> IntArray:
    """Cells of the window inside the minimum range of a bin with blind pixels."""
    n = config.n_bearing_bins
    if config.blind_min_pixels < 1 or proj.blind_bearings_rad.size == 0:
        return np.zeros(0, dtype=np.int64)
    counts = np.bincount(bearing_bin(proj.blind_bearings_rad, proj.hfov_rad, n), minlength=n)
    near = in_fov & (counts[bins] >= config.blind_min_pixels) & (r <= proj.min_range_m)
    rr, cc = np.nonzero(near)
    return ((rr + window.row0) * spec.width_cells + (cc + window.col0)).astype(np.int64)
