"""Target waypoints (paper IV-A): the closest valid depth point of a detection's mask, in the world.

The mask is eroded (its rim mixes object and background depths), each remaining pixel with a
valid depth is back-projected with the pinhole model, and isolated points (fewer than
``min_support_px`` neighbours within ``support_m`` in camera range) are dropped as depth noise.
The remaining ranges are split where consecutive ones (sorted) lie more than ``max_gap_m``
apart, and only the largest group is kept: where the mask and the depth image disagree at an
occluding edge (the Kinect's edges are noisy, a detector's masks are not exact), a band of mask
pixels carries the nearer occluder's depth, enough of them to pass the support test, and the
closest point would be the occluder's (seen in the twin: waypoints 1.8 m from any instance, and
the target declared found there). The waypoint is the pixel at a low percentile of the kept
camera ranges, lifted to the world with the frame's ``T_world_camera``.

A detection nearer than the depth camera measures has no waypoint (the Kinect returns nothing below
0.8 m). :func:`nearer_than_depth` tells that case from "too far" by the floor: a mask pixel whose ray
meets the floor (world z = 0) within the camera's range would show either the object or the floor
at a measurable depth, so when nearly all such pixels of the mask have no depth, the object stands
in front of the camera's minimum range, and a bound on where it is follows from the pinhole model.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from finder.errors import ConfigError
from finder.geometry import FloatArray, transform_points
from finder.types import Detection, RgbdFrame


@dataclass(frozen=True)
class WaypointConfig:
    erosion_px: int = 2
    closest_percentile: float = 2.0
    support_m: float = 0.05
    min_support_px: int = 5
    min_valid_px: int = 10
    max_gap_m: float = 0.25  # a wider gap in the sorted ranges separates the object from an occluder; 0: off
    # Fewer mask pixels with valid depth (before erosion) than this share of the image make no waypoint
    # (0.15%: 461 px, e.g. 22 x 22, at 640 x 480; 29 px at 160 x 120): a sliver's depth is the least reliable.
    # In the twin a sofa 5 m away, seen through a gap between wall boxes, had valid depth on 4-13 px only,
    # jittered from the wall.
    min_mask_fraction: float = 0.0015
    # nearer_than_depth: at least this share of the mask's pixels whose rays meet the floor within
    # the depth range have no depth (the rest may be the noisy rim, or the floor between the legs)
    blind_share: float = 0.9
    # ... and only rays meeting the floor nearer than this share of the maximum range: the frame's pose
    # assumes a level camera, and a pitch of a fraction of a degree (braking, a sprung base) moves where a
    # ray near the maximum meets the floor by decimetres (0.25 deg: 0.23 m at 4 m from 0.30 m up)
    blind_floor_within: float = 0.8

    def __post_init__(self) -> None:
        if self.erosion_px < 0 or self.min_support_px < 1 or self.min_valid_px < 1:
            raise ConfigError("WaypointConfig: erosion_px >= 0, min_support_px >= 1, min_valid_px >= 1")
        if not 0.0 <= self.closest_percentile <= 100.0:
            raise ConfigError("WaypointConfig.closest_percentile must be in [0, 100]")
        if self.support_m <= 0.0 or self.max_gap_m < 0.0 or not 0.0 <= self.min_mask_fraction < 1.0:
            raise ConfigError("WaypointConfig needs support_m > 0, max_gap_m >= 0 and min_mask_fraction in [0, 1)")
        if not (0.0 < self.blind_share <= 1.0 and 0.0 < self.blind_floor_within <= 1.0):
            raise ConfigError("WaypointConfig.blind_share and blind_floor_within must be in (0, 1]")


@dataclass(frozen=True)
class TargetWaypoint:
    """A detected target's closest surface point: world position, camera range, source pixel."""

    label: str
    score: float
    point_world: FloatArray  # (3,)
    range_m: float
    pixel_uv: tuple[int, int]
    stamp_s: float


def _mask_of(frame: RgbdFrame, detection: Detection) -> NDArray[np.bool_]:
    mask = np.asarray(detection.mask, dtype=bool)
    if mask.shape != frame.depth_m.shape:
        raise ConfigError(f"detection mask shape {mask.shape} != depth shape {frame.depth_m.shape}")
    return mask


def _eroded(mask: NDArray[np.bool_], erosion_px: int, min_px: int) -> NDArray[np.bool_]:
    if erosion_px == 0:
        return mask
    kernel = np.ones((2 * erosion_px + 1, 2 * erosion_px + 1), dtype=np.uint8)
    eroded = cv2.erode(mask.astype(np.uint8), kernel).astype(bool)
    return eroded if int(eroded.sum()) >= min_px else mask  # thin objects keep their full mask


def supported(ranges_m: NDArray[np.float64], support_m: float, min_support: int) -> NDArray[np.bool_]:
    """True where at least ``min_support`` values (itself included) lie within ``support_m``."""
    order = np.argsort(ranges_m, kind="stable")
    r = ranges_m[order]
    count = np.searchsorted(r, r + support_m, side="right") - np.searchsorted(r, r - support_m, side="left")
    keep = np.empty(r.size, dtype=bool)
    keep[order] = count >= min_support
    return keep


def largest_range_group(ranges_m: NDArray[np.float64], idx: NDArray[np.intp], max_gap_m: float) -> NDArray[np.intp]:
    """The indices ``idx`` whose ranges form the largest run without a gap over ``max_gap_m`` (ties: the
    nearer run)."""
    order = idx[np.argsort(ranges_m[idx], kind="stable")]
    breaks = np.flatnonzero(np.diff(ranges_m[order]) > max_gap_m) + 1
    groups = np.split(order, breaks)
    return max(groups, key=len)


def closest_point_waypoint(
    frame: RgbdFrame, detection: Detection, config: WaypointConfig | None = None
) -> TargetWaypoint | None:
    """The detection's closest robust surface point, or ``None`` with too little valid depth."""
    cfg = config or WaypointConfig()
    depth = frame.depth_m
    mask = _mask_of(frame, detection)
    with np.errstate(invalid="ignore"):
        valid = np.isfinite(depth) & (depth >= max(frame.min_range_m, 1e-6)) & (depth <= frame.max_range_m)
    if np.count_nonzero(mask & valid) < cfg.min_mask_fraction * mask.size:
        return None  # a sliver of valid depth, counted before erosion (see WaypointConfig)
    region = _eroded(mask, cfg.erosion_px, cfg.min_valid_px) & valid
    v, u = np.nonzero(region)
    if v.size < cfg.min_valid_px:
        return None
    pts = frame.intrinsics.backproject(u.astype(np.float64), v.astype(np.float64), depth[v, u].astype(np.float64))
    ranges = np.linalg.norm(pts, axis=1)
    keep = supported(ranges, cfg.support_m, min(cfg.min_support_px, v.size))
    if not keep.any():
        return None
    idx = np.flatnonzero(keep)
    if cfg.max_gap_m > 0.0:
        idx = largest_range_group(ranges, idx, cfg.max_gap_m)
    target = np.percentile(ranges[idx], cfg.closest_percentile)
    best = int(idx[np.argmin(np.abs(ranges[idx] - target))])
    point = transform_points(np.asarray(frame.T_world_camera, dtype=np.float64), pts[best : best + 1])[0]
    return TargetWaypoint(
        detection.label, detection.score, point, float(ranges[best]), (int(u[best]), int(v[best])), frame.stamp_s
    )


def nearer_than_depth(
    frame: RgbdFrame, detection: Detection, config: WaypointConfig | None = None
) -> FloatArray | None:
    """For a detection standing nearer than the camera's minimum range: a world point (x, y, z) no
    nearer to the camera than some part of the object, else ``None``.

    Counted are the mask's pixels whose ray meets the floor at a z-depth within the camera's range
    (short of its far end by ``blind_floor_within``; :mod:`finder.mapping.projection` calls such rays
    blind when they return nothing): there the camera
    sees the object or, past it, the floor, both measurable unless the object is nearer than
    ``min_range_m``. When there are ``min_valid_px`` or more of them and at least ``blind_share`` of them
    have no depth, each of those rays hits the object before z-depth ``min_range_m``; the point
    returned is, of those rays' points at that depth, the one horizontally nearest the camera: the
    object meets that ray between the camera and it.
    """
    cfg = config or WaypointConfig()
    v, u = np.nonzero(_mask_of(frame, detection))
    if v.size < cfg.min_valid_px or not frame.min_range_m > 0.0:
        return None  # a camera that measures from 0 m has no "nearer than it measures"
    T = np.asarray(frame.T_world_camera, dtype=np.float64)
    rays = frame.intrinsics.backproject(u.astype(np.float64), v.astype(np.float64), np.ones(v.size))
    step = rays @ T[:3, :3].T  # world displacement per metre of z-depth
    height = T[2, 3]
    with np.errstate(divide="ignore", invalid="ignore"):
        floor_depth = np.where(step[:, 2] < 0.0, -height / step[:, 2], np.inf)
    bounded = (frame.min_range_m <= floor_depth) & (floor_depth <= cfg.blind_floor_within * frame.max_range_m)
    if np.count_nonzero(bounded) < cfg.min_valid_px:
        return None
    depth = frame.depth_m[v, u]
    blind = bounded & ~(np.isfinite(depth) & (depth > 0.0))  # no return, as the mapper reads it
    if np.count_nonzero(blind) < cfg.blind_share * np.count_nonzero(bounded):
        return None
    points = T[:3, 3] + frame.min_range_m * step[blind]
    horizontal = np.hypot(points[:, 0] - T[0, 3], points[:, 1] - T[1, 3])
    return np.asarray(points[int(np.argmin(horizontal))], dtype=np.float64)
