"""Wheel odometry as the Kobuki computes it: from wheel encoder increments, never from truth.

Drift comes from three seeded sources, as on a real base: a per-wheel radius error and a
wheel-separation error drawn once per episode (systematic), and zero-mean encoder noise on
each increment proportional to its size (random walk). Slip is whatever the physics does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from finder.types import Pose2D


@dataclass(frozen=True)
class OdometryNoiseConfig:
    """All zero means exact odometry (up to physical wheel slip)."""

    wheel_radius_error_std: float = 0.0  # relative, drawn once per wheel
    wheel_separation_error_std: float = 0.0  # relative, drawn once
    encoder_noise_std: float = 0.0  # relative to each increment

    @classmethod
    def kobuki_like(cls) -> OdometryNoiseConfig:
        """About 1 cm of drift per metre and under a degree per quarter turn (a Kobuki's wheel odometry)."""
        return cls(wheel_radius_error_std=0.003, wheel_separation_error_std=0.004, encoder_noise_std=0.01)


@dataclass(frozen=True)
class WheelGeometry:
    radius_m: float = 0.035
    separation_m: float = 0.23


class WheelOdometry:
    """Integrates wheel angle increments into a pose in the odom frame (exact arcs)."""

    def __init__(
        self, geometry: WheelGeometry, noise: OdometryNoiseConfig, rng: np.random.Generator, start: Pose2D
    ) -> None:
        self._noise = noise
        self._rng = rng
        left_scale, right_scale = 1.0 + noise.wheel_radius_error_std * rng.standard_normal(2)
        self._radius_left_m = geometry.radius_m * float(left_scale)
        self._radius_right_m = geometry.radius_m * float(right_scale)
        self._separation_m = geometry.separation_m * (1.0 + noise.wheel_separation_error_std * rng.standard_normal())
        self.pose = start
        self.linear_mps = 0.0
        self.angular_radps = 0.0

    def update(self, delta_left_rad: float, delta_right_rad: float, dt_s: float) -> Pose2D:
        if self._noise.encoder_noise_std > 0.0:
            e_left, e_right = self._rng.standard_normal(2) * self._noise.encoder_noise_std
            delta_left_rad += abs(delta_left_rad) * float(e_left)
            delta_right_rad += abs(delta_right_rad) * float(e_right)
        ds_left = delta_left_rad * self._radius_left_m
        ds_right = delta_right_rad * self._radius_right_m
        ds = 0.5 * (ds_left + ds_right)
        dyaw = (ds_right - ds_left) / self._separation_m
        self.pose = self.pose.compose(arc_displacement(ds, dyaw))
        if dt_s > 0.0:
            self.linear_mps = ds / dt_s
            self.angular_radps = dyaw / dt_s
        return self.pose


def arc_displacement(distance_m: float, dyaw_rad: float) -> Pose2D:
    """Body-frame displacement after travelling ``distance_m`` along an arc turning ``dyaw_rad``."""
    if abs(dyaw_rad) < 1e-9:
        return Pose2D(distance_m, 0.0, dyaw_rad)
    radius = distance_m / dyaw_rad
    return Pose2D(radius * math.sin(dyaw_rad), radius * (1.0 - math.cos(dyaw_rad)), dyaw_rad)
