"""Rigid-body helpers on plain numpy arrays (4x4 homogeneous transforms, REP-103 frames).

A transform named ``T_a_b`` maps points expressed in frame ``b`` into frame ``a``:
``p_a = T_a_b @ p_b``. Composition reads left to right: ``T_a_c = T_a_b @ T_b_c``.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def rot_x(angle_rad: float) -> FloatArray:
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(angle_rad: float) -> FloatArray:
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(angle_rad: float) -> FloatArray:
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rpy_to_matrix(roll_rad: float, pitch_rad: float, yaw_rad: float) -> FloatArray:
    """URDF convention: fixed-axis roll about x, then pitch about y, then yaw about z."""
    return rot_z(yaw_rad) @ rot_y(pitch_rad) @ rot_x(roll_rad)


def make_transform(rotation: FloatArray, translation_m: FloatArray | tuple[float, float, float]) -> FloatArray:
    T = np.eye(4)
    T[:3, :3] = rotation
    T[:3, 3] = np.asarray(translation_m, dtype=np.float64)
    return T


def invert_transform(T_a_b: FloatArray) -> FloatArray:
    """Inverse of a rigid transform without a general matrix inverse."""
    R = T_a_b[:3, :3]
    t = T_a_b[:3, 3]
    T_b_a = np.eye(4)
    T_b_a[:3, :3] = R.T
    T_b_a[:3, 3] = -R.T @ t
    return T_b_a


def transform_points(T_a_b: FloatArray, points_b: FloatArray) -> FloatArray:
    """Apply ``T_a_b`` to an (N, 3) array of points."""
    return points_b @ T_a_b[:3, :3].T + T_a_b[:3, 3]


def wrap_angle(angle_rad: float) -> float:
    """Wrap to [-pi, pi)."""
    return (angle_rad + math.pi) % (2.0 * math.pi) - math.pi


# Camera optical frame (z forward, x right, y down) relative to a REP-103 body frame
# (x forward, y left, z up): the URDF rpy (-pi/2, 0, -pi/2).
R_BODY_OPTICAL: FloatArray = rpy_to_matrix(-math.pi / 2.0, 0.0, -math.pi / 2.0)


def level_camera_pose(x_m: float, y_m: float, z_m: float, yaw_rad: float) -> FloatArray:
    """``T_world_camera`` of an optical frame at (x, y, z) looking horizontally along ``yaw_rad``."""
    return make_transform(rot_z(yaw_rad) @ R_BODY_OPTICAL, (x_m, y_m, z_m))


def look_at_camera_pose(eye_m: FloatArray, target_m: FloatArray) -> FloatArray:
    """``T_world_camera`` of an optical frame at ``eye_m`` whose z axis points at ``target_m``
    (image x to the right, y down; not defined for a vertical line of sight)."""
    z = (target_m - eye_m) / np.linalg.norm(target_m - eye_m)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    return make_transform(np.stack([x, np.cross(z, x), z], axis=1), eye_m)
