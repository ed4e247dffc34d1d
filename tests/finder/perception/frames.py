"""Synthetic RGB-D frames with analytic geometry (no simulator)."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from finder.geometry import level_camera_pose
from finder.types import CameraIntrinsics, Detection, RgbdFrame

INTR = CameraIntrinsics.from_fov(160, 120, math.radians(57.0), math.radians(43.0))


def camera_pose(x_m: float = 0.0, y_m: float = 0.0, z_m: float = 0.3, yaw_rad: float = 0.0) -> np.ndarray:
    """T_world_camera of an optical frame on a body at (x, y, z) facing ``yaw_rad``."""
    return level_camera_pose(x_m, y_m, z_m, yaw_rad)


def sphere_depth(
    centre_optical: tuple[float, float, float], radius_m: float, intr: CameraIntrinsics = INTR
) -> NDArray[np.float32]:
    """z-depth image of a sphere (0 where the ray misses it), by ray-sphere intersection."""
    v, u = np.mgrid[0 : intr.height_px, 0 : intr.width_px]
    rays = np.stack(
        [(u - intr.cx_px) / intr.fx_px, (v - intr.cy_px) / intr.fy_px, np.ones(u.shape)], axis=-1
    )  # direction with z = 1, so the ray parameter is the z-depth
    c = np.asarray(centre_optical, dtype=np.float64)
    a = np.sum(rays * rays, axis=-1)
    b = -2.0 * rays @ c
    cc = float(c @ c) - radius_m**2
    disc = b * b - 4.0 * a * cc
    t = np.where(disc >= 0.0, (-b - np.sqrt(np.clip(disc, 0.0, None))) / (2.0 * a), 0.0)
    return np.where(disc >= 0.0, t, 0.0).astype(np.float32)


def make_frame(
    depth_m: NDArray[np.float32],
    T_world_camera: np.ndarray | None = None,
    rgb: NDArray[np.uint8] | None = None,
    intr: CameraIntrinsics = INTR,
) -> RgbdFrame:
    if rgb is None:
        rgb = np.zeros((intr.height_px, intr.width_px, 3), dtype=np.uint8)
    T = camera_pose() if T_world_camera is None else T_world_camera
    return RgbdFrame(0.0, rgb, depth_m.astype(np.float32), intr, T, 0.4, 8.0)


def detection(label: str, mask: NDArray[np.bool_], score: float = 0.9) -> Detection:
    rows = np.flatnonzero(mask.any(axis=1))
    cols = np.flatnonzero(mask.any(axis=0))
    return Detection(label, score, (int(cols[0]), int(rows[0]), int(cols[-1]) + 1, int(rows[-1]) + 1), mask)


def box_detection(label: str, box: tuple[int, int, int, int], score: float = 0.9) -> Detection:
    mask = np.zeros((INTR.height_px, INTR.width_px), dtype=bool)
    mask[box[1] : box[3], box[0] : box[2]] = True
    return Detection(label, score, box, mask)
