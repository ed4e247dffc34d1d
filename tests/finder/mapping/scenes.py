"""Analytic RGB-D test scenes: a floor (z = 0) and axis-aligned boxes, rendered exactly."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from finder.geometry import level_camera_pose
from finder.types import CameraIntrinsics, Detection, RgbdFrame

KINECT_320 = CameraIntrinsics.from_fov(320, 240, math.radians(57.0), math.radians(43.0))
KINECT_160 = CameraIntrinsics.from_fov(160, 120, math.radians(57.0), math.radians(43.0))


@dataclass(frozen=True)
class Box:
    x0: float
    x1: float
    y0: float
    y1: float
    z0: float = 0.0
    z1: float = 2.0
    label: str = "wall"


def camera_pose(x_m: float, y_m: float, yaw_rad: float, height_m: float = 0.3) -> np.ndarray:
    """T_world_camera of a level camera at (x, y, height) looking along ``yaw_rad``."""
    return level_camera_pose(x_m, y_m, height_m, yaw_rad)


def render(
    boxes: list[Box],
    T_world_camera: np.ndarray,
    intr: CameraIntrinsics = KINECT_320,
    max_range_m: float = 4.0,
    min_range_m: float = 0.4,
) -> tuple[np.ndarray, np.ndarray]:
    """(z-depth image with 0 = invalid, index of the hit box per pixel or -1 for floor/none)."""
    v, u = np.mgrid[0 : intr.height_px, 0 : intr.width_px]
    rays = np.stack([(u - intr.cx_px) / intr.fx_px, (v - intr.cy_px) / intr.fy_px, np.ones(u.shape)], -1)
    d = rays.reshape(-1, 3) @ T_world_camera[:3, :3].T  # world ray with unit optical-z component
    o = T_world_camera[:3, 3]
    with np.errstate(divide="ignore", invalid="ignore"):
        best = np.where(d[:, 2] < 0, -o[2] / d[:, 2], np.inf)
        hit = np.full(best.shape, -1)
        for i, b in enumerate(boxes):
            lo = (np.array([b.x0, b.y0, b.z0]) - o) / d
            hi = (np.array([b.x1, b.y1, b.z1]) - o) / d
            t_in = np.nanmax(np.minimum(lo, hi), axis=1)
            t_out = np.nanmin(np.maximum(lo, hi), axis=1)
            ok = (t_in <= t_out) & (t_in > 0) & (t_in < best)
            best = np.where(ok, t_in, best)
            hit = np.where(ok, i, hit)
    depth = np.where((best >= min_range_m) & (best <= max_range_m), best, 0.0)
    shape = (intr.height_px, intr.width_px)
    return depth.reshape(shape).astype(np.float32), hit.reshape(shape)


def frame(
    boxes: list[Box], T_world_camera: np.ndarray, intr: CameraIntrinsics = KINECT_320, max_range_m: float = 4.0
) -> RgbdFrame:
    depth, _ = render(boxes, T_world_camera, intr, max_range_m)
    rgb = np.zeros((intr.height_px, intr.width_px, 3), dtype=np.uint8)
    return RgbdFrame(0.0, rgb, depth, intr, T_world_camera, 0.4, max_range_m)


def detections(boxes: list[Box], T_world_camera: np.ndarray, intr: CameraIntrinsics = KINECT_320) -> list[Detection]:
    """One perfect detection per visible non-wall box, its mask the pixels that see it."""
    return observe(boxes, T_world_camera, intr)[1]


def observe(
    boxes: list[Box], T_world_camera: np.ndarray, intr: CameraIntrinsics = KINECT_320, max_range_m: float = 4.0
) -> tuple[RgbdFrame, list[Detection]]:
    """A frame and its perfect detections from a single render."""
    depth, hit = render(boxes, T_world_camera, intr, max_range_m)
    rgb = np.zeros((intr.height_px, intr.width_px, 3), dtype=np.uint8)
    f = RgbdFrame(0.0, rgb, depth, intr, T_world_camera, 0.4, max_range_m)
    out = []
    for i, b in enumerate(boxes):
        mask = (hit == i) & (depth > 0)
        if b.label != "wall" and mask.any():
            vv, uu = np.nonzero(mask)
            box = (int(uu.min()), int(vv.min()), int(uu.max()) + 1, int(vv.max()) + 1)
            out.append(Detection(b.label, 0.9, box, mask))
    return f, out


def wall_x(x: float, y0: float, y1: float, t: float = 0.03) -> Box:
    """A wall centred on the line x = ``x`` from y0 to y1, ``t`` thick (3 cm keeps both faces
    inside the cell of a 5 cm grid whose centre is ``x``)."""
    return Box(x - t / 2, x + t / 2, y0, y1)


def wall_y(y: float, x0: float, x1: float, t: float = 0.03) -> Box:
    return Box(x0, x1, y - t / 2, y + t / 2)


def room_with_corridor() -> list[Box]:
    """A 4 x 4 m room centred on the origin; a 1 m doorway in its east wall opens on a corridor
    (y in [-0.5, 0.5]) that runs east to x = 10 m, beyond the sensor's 4 m range.

    Walls are centred on cell centres of a 5 cm grid with origin -10 m (x = 2.025 etc).
    """
    e = 2.025
    return [
        wall_x(-e, -e, e),
        wall_y(-e, -e, e),
        wall_y(e, -e, e),
        wall_x(e, -e, -0.525),
        wall_x(e, 0.525, e),
        wall_y(0.525, e, 10.0),
        wall_y(-0.525, e, 10.0),
    ]
