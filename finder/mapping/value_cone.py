"""VLFM's value-map cone: the field of view cut at each image column's farthest depth.

VLFM updates its value map over a cone that is not occlusion-aware in the way the occupancy
ray-cast is: each image column's depth is reduced to its maximum, and every cell of the FOV sector
nearer (along the optical axis) than the maximum depth of its column is lit, obstacles and the
space behind a low object included. Depth pixels with no return beyond the range (a door onto a
long corridor) count as the maximum range, as Habitat's depth clipped to its maximum does; those
the projection judges blind (something nearer than the minimum range) do not lengthen a column.

Here a column is one of ``n_columns`` equal bearing bins across the FOV (VLFM spaces its columns
evenly in angle too), and a cell belongs to the bin of its centre's bearing. Every cell of the
sector is lit, those on its exact edge included: their cone value cos^2(pi/2) is raised to the
smallest normal float32, so the value map's confidence floor (VLFM's 0.25) applies to them as VLFM
applies it to the edge of its drawn sector.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from finder.mapping.grid import GridSpec, IntArray
from finder.mapping.projection import ProjectedDepth
from finder.mapping.visibility import Window, bearing_bin, cone_weight, polar_cells

FloatArray32 = NDArray[np.float32]


def column_reach_m(proj: ProjectedDepth, n_columns: int) -> NDArray[np.float64]:
    """Per bearing bin, the farthest forward (optical-axis) distance its pixels reach, capped at the range."""
    reach = np.zeros(n_columns)
    if proj.range_xy_m.size:
        bins = bearing_bin(proj.bearing_rad, proj.hfov_rad, n_columns)
        np.maximum.at(reach, bins, proj.range_xy_m * np.cos(proj.bearing_rad))
    reach[_far_columns(proj, n_columns)] = proj.max_range_m
    return np.minimum(reach, proj.max_range_m)


def column_depth_cone(spec: GridSpec, proj: ProjectedDepth, n_columns: int) -> tuple[IntArray, FloatArray32]:
    """(flat index, cone value) of the cells VLFM's cone lights this frame (see the module docstring)."""
    reach = column_reach_m(proj, n_columns)
    window = Window.around(spec, proj.camera_x_m, proj.camera_y_m, proj.max_range_m)
    r, bearing = polar_cells(spec, window, proj)
    in_fov = np.abs(bearing) <= proj.hfov_rad / 2.0
    bins = bearing_bin(bearing, proj.hfov_rad, n_columns)
    lit = in_fov & (r <= proj.max_range_m) & (r * np.cos(bearing) < reach[bins])
    rr, cc = np.nonzero(lit)
    flat = ((rr + window.row0) * spec.width_cells + (cc + window.col0)).astype(np.int64)
    cone = cone_weight(bearing[rr, cc], proj.hfov_rad).astype(np.float32)
    return flat, np.maximum(cone, np.finfo(np.float32).tiny)


def _far_columns(proj: ProjectedDepth, n: int) -> NDArray[np.bool_]:
    """The bins holding a no-return pixel that is not blind (each blind pixel is also an invalid one)."""
    invalid = np.bincount(bearing_bin(proj.invalid_bearings_rad, proj.hfov_rad, n), minlength=n)
    blind = np.bincount(bearing_bin(proj.blind_bearings_rad, proj.hfov_rad, n), minlength=n)
    return invalid > blind
