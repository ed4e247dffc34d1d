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
