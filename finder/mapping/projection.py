"""Depth image -> world points, with per-intrinsics ray tables computed once.

The projector subsamples the image by a fixed pixel stride (every ``stride``-th row and column),
so a 320x240 frame at stride 2 yields at most 160x120 points. Only valid pixels (depth inside
``[min_range_m, max_range_m]``) become points.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numba
import numpy as np
from numpy.typing import NDArray

from finder.errors import FinderError
from finder.geometry import FloatArray
from finder.types import CameraIntrinsics, RgbdFrame

IntArray = NDArray[np.int64]


class FrameError(FinderError, ValueError):
    """An RGB-D frame is malformed (shape, pose or range); the message names the field."""


@dataclass(frozen=True)
class ProjectedDepth:
    """The valid, subsampled pixels of one depth frame, lifted to the world frame.

    ``u_px``/``v_px`` index the original image (so detection masks can be sampled at them);
    ``range_xy_m`` and ``bearing_rad`` are each point's horizontal distance and direction from
    the camera, the bearing measured from the camera's heading, counter-clockwise positive.
    """

    points_world: FloatArray  # (N, 3)
    u_px: IntArray  # (N,)
    v_px: IntArray  # (N,)
    range_xy_m: FloatArray  # (N,)
    bearing_rad: FloatArray  # (N,)
    camera_x_m: float
    camera_y_m: float
    camera_z_m: float
    camera_yaw_rad: float
    hfov_rad: float
    max_range_m: float
    invalid_bearings_rad: FloatArray  # bearings of invalid pixels (for optional clearing)
    image_shape: tuple[int, int]  # (rows, cols) of the depth image
    # Bearings of pixels with no return although their ray meets the floor inside the valid range:
    # something stands nearer than the minimum range (the Kinect's blind zone) in that direction.
    blind_bearings_rad: FloatArray = field(default_factory=lambda: np.zeros(0))
    min_range_m: float = 0.0


def camera_heading_rad(T_world_camera: FloatArray) -> float:
    """Yaw of the optical axis (z) projected on the ground plane."""
    axis = T_world_camera[:3, 2]
    if math.hypot(axis[0], axis[1]) < 1e-6:
        raise FrameError("T_world_camera: the optical axis points straight up or down; no heading")
    return math.atan2(axis[1], axis[0])


def validate_frame(frame: RgbdFrame) -> None:
    """Raise a FrameError naming the first inconsistent field of ``frame``."""
    intr = frame.intrinsics
    if frame.depth_m.shape != (intr.height_px, intr.width_px):
        raise FrameError(
            f"depth_m shape {frame.depth_m.shape} != intrinsics ({intr.height_px}, {intr.width_px})"
        )
    T = np.asarray(frame.T_world_camera)
    if T.shape != (4, 4) or not np.all(np.isfinite(T)):
        raise FrameError("T_world_camera must be a finite 4x4 transform")
    if not 0.0 <= frame.min_range_m < frame.max_range_m or not math.isfinite(frame.max_range_m):
        raise FrameError(f"range [{frame.min_range_m}, {frame.max_range_m}] m is not a valid interval")


class DepthProjector:
    """Back-projects strided depth pixels; caches the ray table of the last intrinsics seen."""

    def __init__(self, stride_px: int = 2) -> None:
        if stride_px < 1:
            raise FrameError(f"stride_px must be >= 1, got {stride_px}")
        self.stride_px = stride_px
        self._intrinsics: CameraIntrinsics | None = None
        self._rays: FloatArray = np.zeros((0, 3))
        self._u: IntArray = np.zeros(0, dtype=np.int64)
        self._v: IntArray = np.zeros(0, dtype=np.int64)

    def _table(self, intr: CameraIntrinsics) -> None:
        if intr == self._intrinsics:
            return
        s = self.stride_px
        v, u = np.mgrid[s // 2 : intr.height_px : s, s // 2 : intr.width_px : s]
        self._u = u.ravel().astype(np.int64)
        self._v = v.ravel().astype(np.int64)
        self._rays = np.stack(
            [(self._u - intr.cx_px) / intr.fx_px, (self._v - intr.cy_px) / intr.fy_px, np.ones(self._u.size)],
            axis=-1,
        )
        self._intrinsics = intr

    def project(self, frame: RgbdFrame) -> ProjectedDepth:
        validate_frame(frame)
        self._table(frame.intrinsics)
        T = np.asarray(frame.T_world_camera, dtype=np.float64)
        R, t = T[:3, :3], np.ascontiguousarray(T[:3, 3])
        yaw = camera_heading_rad(T)
        rays_world = self._rays @ R.T  # (M, 3) ray per strided pixel, world frame, at depth 1
        pts, u, v, range_xy, offsets, invalid, blind = _lift(
            frame.depth_m, self._u, self._v, rays_world, t, frame.min_range_m, frame.max_range_m
        )
        # Bearings by numpy's arctan2, outside the compiled loop: its SIMD version differs from libm's
        # (which the loop would use) in the last bit of some angles, and the bearing bins follow numpy's.
        return ProjectedDepth(
            points_world=pts,
            u_px=u,
            v_px=v,
            range_xy_m=range_xy,
            bearing_rad=_wrap(np.arctan2(offsets[:, 1], offsets[:, 0]) - yaw),
            camera_x_m=float(t[0]),
            camera_y_m=float(t[1]),
            camera_z_m=float(t[2]),
            camera_yaw_rad=yaw,
            hfov_rad=frame.intrinsics.hfov_rad,
            max_range_m=frame.max_range_m,
            invalid_bearings_rad=_wrap(np.arctan2(invalid[:, 1], invalid[:, 0]) - yaw),
            image_shape=(frame.intrinsics.height_px, frame.intrinsics.width_px),
            blind_bearings_rad=_wrap(np.arctan2(blind[:, 1], blind[:, 0]) - yaw),
            min_range_m=frame.min_range_m,
        )


@numba.njit(cache=True)
def _lift(
    depth_img: NDArray[np.floating], us: IntArray, vs: IntArray, rays_world: FloatArray, t: FloatArray,
    min_range_m: float, max_range_m: float,
) -> tuple[FloatArray, IntArray, IntArray, FloatArray, FloatArray, FloatArray, FloatArray]:
    """One pass over the strided pixels (compiled: the numpy version took ~1.3 ms a frame).

    Valid depths become points, with their pixel, horizontal range and (x, y) offset from the
    camera; pixels with no return (0, or not finite) or beyond the maximum range give their ray's
    (x, y) as invalid; those with no return whose ray meets the floor inside the valid range, as blind."""
    m = us.size
    pts = np.empty((m, 3))
    u_out = np.empty(m, np.int64)
    v_out = np.empty(m, np.int64)
    range_xy = np.empty(m)
    offsets = np.empty((m, 2))
    invalid = np.empty((m, 2))
    blind = np.empty((m, 2))
    n = n_invalid = n_blind = 0
    lowest = max(min_range_m, 1e-6)
    for k in range(m):
        d = float(depth_img[vs[k], us[k]])
        if not np.isfinite(d):
            d = 0.0
        rx, ry, rz = rays_world[k, 0], rays_world[k, 1], rays_world[k, 2]
        if lowest <= d <= max_range_m:
            px, py = rx * d + t[0], ry * d + t[1]
            pts[n, 0], pts[n, 1], pts[n, 2] = px, py, rz * d + t[2]
            u_out[n], v_out[n] = us[k], vs[k]
            offsets[n, 0], offsets[n, 1] = px - t[0], py - t[1]
            range_xy[n] = np.hypot(offsets[n, 0], offsets[n, 1])
            n += 1
            continue
        if d == 0.0 or d > max_range_m:
            invalid[n_invalid, 0], invalid[n_invalid, 1] = rx, ry
            n_invalid += 1
        if d == 0.0 and rz < 0.0 and min_range_m <= -t[2] / rz <= max_range_m:
            blind[n_blind, 0], blind[n_blind, 1] = rx, ry
            n_blind += 1
    return pts[:n], u_out[:n], v_out[:n], range_xy[:n], offsets[:n], invalid[:n_invalid], blind[:n_blind]


def _wrap(angle_rad: FloatArray) -> FloatArray:
    return (angle_rad + np.pi) % (2.0 * np.pi) - np.pi
