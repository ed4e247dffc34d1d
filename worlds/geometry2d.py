"""Planar geometry of footprints: oriented rectangles, overlap tests, point-in-polygon."""

from __future__ import annotations

import itertools
import math

import numpy as np
from numpy.typing import NDArray

from worlds.model import Point, Wall

Corners = NDArray[np.float64]  # (4, 2), counter-clockwise


def rect_corners(cx: float, cy: float, width_m: float, depth_m: float, yaw_rad: float) -> Corners:
    """Corners of a ``width`` (local x) by ``depth`` (local y) rectangle rotated by ``yaw_rad``."""
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    hw, hd = width_m / 2.0, depth_m / 2.0
    local = np.array([[-hw, -hd], [hw, -hd], [hw, hd], [-hw, hd]])
    rot = np.array([[c, -s], [s, c]])
    return local @ rot.T + np.array([cx, cy])


def wall_corners(wall: Wall) -> Corners:
    """The footprint of a wall, extended by half its thickness at both ends to close corners."""
    (x0, y0), (x1, y1) = wall.start, wall.end
    length = math.hypot(x1 - x0, y1 - y0)
    return rect_corners((x0 + x1) / 2, (y0 + y1) / 2, length + wall.thickness_m, wall.thickness_m, wall.yaw_rad)


def _axes(corners: Corners) -> NDArray[np.float64]:
    edges = np.roll(corners, -1, axis=0) - corners
    normals = np.stack([-edges[:, 1], edges[:, 0]], axis=1)
    lengths = np.linalg.norm(normals, axis=1, keepdims=True)
    return np.asarray(normals / np.maximum(lengths, 1e-12))


def overlap_depth(a: Corners, b: Corners) -> float:
    """Minimum penetration depth of two convex polygons by the separating-axis test (<= 0: apart)."""
    depth = math.inf
    for axis in np.concatenate([_axes(a), _axes(b)]):
        pa, pb = a @ axis, b @ axis
        depth = min(depth, min(pa.max(), pb.max()) - max(pa.min(), pb.min()))
        if depth <= 0.0:
            return depth
    return float(depth)


def rects_overlap(a: Corners, b: Corners, tolerance_m: float = 1e-6) -> bool:
    return overlap_depth(a, b) > tolerance_m


def point_in_polygon(x: float, y: float, polygon: tuple[Point, ...]) -> bool:
    """Even-odd rule; points on the boundary count as inside within 1e-9."""
    inside = False
    n = len(polygon)
    for i in range(n):
        (x0, y0), (x1, y1) = polygon[i], polygon[(i + 1) % n]
        if _on_segment(x, y, x0, y0, x1, y1):
            return True
        if (y0 > y) != (y1 > y):
            x_cross = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
            if x < x_cross:
                inside = not inside
    return inside


def _on_segment(x: float, y: float, x0: float, y0: float, x1: float, y1: float) -> bool:
    cross = (x1 - x0) * (y - y0) - (y1 - y0) * (x - x0)
    if abs(cross) > 1e-9:
        return False
    return min(x0, x1) - 1e-9 <= x <= max(x0, x1) + 1e-9 and min(y0, y1) - 1e-9 <= y <= max(y0, y1) + 1e-9


def corners_in_polygon(corners: Corners, polygon: tuple[Point, ...]) -> bool:
    """True when every corner and edge midpoint lies inside the (rectilinear) polygon."""
    mids = (corners + np.roll(corners, -1, axis=0)) / 2.0
    return all(point_in_polygon(float(p[0]), float(p[1]), polygon) for p in np.concatenate([corners, mids]))


def segment_intersects_rect(p0: Point, p1: Point, corners: Corners) -> bool:
    """Whether a segment crosses a convex polygon (thin-rectangle SAT)."""
    yaw = math.atan2(p1[1] - p0[1], p1[0] - p0[0])
    seg = rect_corners((p0[0] + p1[0]) / 2, (p0[1] + p1[1]) / 2, math.dist(p0, p1), 1e-4, yaw)
    return rects_overlap(seg, corners, 0.0)


def rectilinear_rectangles(polygon: tuple[Point, ...]) -> list[tuple[float, float, float, float]]:
    """Split a simple axis-aligned polygon into (x0, y0, x1, y1) rectangles: one per x slab (between
    consecutive vertex xs) and run of inside y. A slab's runs lie between consecutive pairs of the y at
    which the polygon's edges cross the slab's middle: O(slabs x edges), vectorised per slab."""
    pts = np.asarray(polygon, dtype=np.float64)
    nxt = np.roll(pts, -1, axis=0)
    spans = nxt[:, 0] != pts[:, 0]  # edges with an x extent (vertical ones never cross a slab's middle)
    x0, y0, x1, y1 = pts[spans, 0], pts[spans, 1], nxt[spans, 0], nxt[spans, 1]
    lo, hi = np.minimum(x0, x1), np.maximum(x0, x1)
    xs = sorted({p[0] for p in polygon})
    out: list[tuple[float, float, float, float]] = []
    for xa, xb in itertools.pairwise(xs):
        xm = (xa + xb) / 2
        crossing = (lo < xm) & (xm < hi)
        ys = np.sort(y0[crossing] + (xm - x0[crossing]) * (y1[crossing] - y0[crossing]) / (x1[crossing] - x0[crossing]))
        out.extend((xa, float(ya), xb, float(yb)) for ya, yb in zip(ys[0::2], ys[1::2], strict=False))
    return out
