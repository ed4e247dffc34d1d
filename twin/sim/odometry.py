"""Odometry as kobuki_node computes it: position from wheel encoder increments, heading from the
Kobuki's gyro (its ``use_imu_heading`` default), never from truth.

Drift comes from seeded sources, as on a real base: a per-wheel radius error and a
wheel-separation error drawn once per episode (systematic), zero-mean encoder noise on each
increment proportional to its size (random walk), and a gyro with a constant bias drawn once
per episode and white rate noise. Slip is whatever the physics does: the wheels slip in
turns, which made wheel-only headings drift by ten degrees over a point-goal trial, and the
gyro does not see it.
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
    heading_from_gyro: bool = True  # False: heading from the wheels too (their slip included)
    gyro_bias_std_radps: float = 0.0  # drawn once
    gyro_noise_radps_per_sqrt_hz: float = 0.0  # white rate noise density

    @classmethod
    def kobuki_like(cls) -> OdometryNoiseConfig:
        """About 1 cm of drift per metre from the wheels; the gyro's bias (1 deg/min) and noise
        (0.03 deg/s/sqrt(Hz)) are typical of a factory-calibrated MEMS gyro, assumed, not measured."""
        return cls(wheel_radius_error_std=0.003, wheel_separation_error_std=0.004, encoder_noise_std=0.01,
                   gyro_bias_std_radps=math.radians(1.0) / 60.0,
                   gyro_noise_radps_per_sqrt_hz=math.radians(0.03))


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
        self._gyro_bias_radps = noise.gyro_bias_std_radps * float(rng.standard_normal())
        self.pose = start
        self.linear_mps = 0.0
        self.angular_radps = 0.0

    def update(
        self, delta_left_rad: float, delta_right_rad: float, dt_s: float, true_dyaw_rad: float | None = None
    ) -> Pose2D:
        """One increment. ``true_dyaw_rad``: the body's real turn over it, which the gyro measures
        (with its bias and noise); without it, or with ``heading_from_gyro`` off, the wheels give
        the heading."""
        if self._noise.encoder_noise_std > 0.0:
            e_left, e_right = self._rng.standard_normal(2) * self._noise.encoder_noise_std
            delta_left_rad += abs(delta_left_rad) * float(e_left)
            delta_right_rad += abs(delta_right_rad) * float(e_right)
        ds_left = delta_left_rad * self._radius_left_m
        ds_right = delta_right_rad * self._radius_right_m
        ds = 0.5 * (ds_left + ds_right)
        dyaw = (ds_right - ds_left) / self._separation_m
        if self._noise.heading_from_gyro and true_dyaw_rad is not None:
            dyaw = true_dyaw_rad + self._gyro_bias_radps * dt_s
            if self._noise.gyro_noise_radps_per_sqrt_hz > 0.0 and dt_s > 0.0:
                dyaw += self._noise.gyro_noise_radps_per_sqrt_hz * math.sqrt(dt_s) * float(self._rng.standard_normal())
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
