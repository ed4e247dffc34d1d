"""Wheel odometry: exact arcs, the noise-off square, reproducible drift."""

from __future__ import annotations

import math

import numpy as np
import pytest

from finder.types import Pose2D, VelocityCommand
from twin.odometry import OdometryNoiseConfig, WheelGeometry, WheelOdometry, arc_displacement
from twin.robot import TurtleBot2, TurtleBot2Config
from twin.sim import SimConfig, Simulation

from .helpers import make_robot
from .test_drive import run


def test_arc_displacement_hand_computed() -> None:
    # A quarter circle of radius 1 m: 1 m forward and 1 m left, heading +90 deg.
    d = arc_displacement(math.pi / 2, math.pi / 2)
    assert (d.x_m, d.y_m, d.yaw_rad) == pytest.approx((1.0, 1.0, math.pi / 2))
    assert arc_displacement(0.5, 0.0) == Pose2D(0.5, 0.0, 0.0)


def test_wheel_increments_integrate_exactly() -> None:
    odom = WheelOdometry(WheelGeometry(), OdometryNoiseConfig(), np.random.default_rng(0), Pose2D(1.0, 2.0, 0.0))
    # Spin in place: wheels +-theta give yaw = 2 r theta / b.
    odom.update(-1.0, 1.0, 0.1)
    assert odom.pose.yaw_rad == pytest.approx(2 * 0.035 / 0.23)
    assert (odom.pose.x_m, odom.pose.y_m) == pytest.approx((1.0, 2.0))
    assert odom.angular_radps == pytest.approx(2 * 0.035 / 0.23 / 0.1)


def drive_square(robot: TurtleBot2, side_m: float = 1.25) -> None:
    run(robot, VelocityCommand(0.0, 0.0), 0.5)
    for _ in range(4):
        run(robot, VelocityCommand(0.3, 0.0), side_m / 0.3)
        run(robot, VelocityCommand(0.0, 0.0), 1.0)
        run(robot, VelocityCommand(0.0, 1.0), math.pi / 2)
        run(robot, VelocityCommand(0.0, 0.0), 1.0)


def test_noise_off_odometry_tracks_truth_over_a_5m_square(sim: Simulation) -> None:
    robot = make_robot(sim, start=Pose2D(-0.6, -0.6, 0.0))
    drive_square(robot)
    truth, odom = robot.ground_truth_pose(), robot.odometry().pose
    assert truth.distance_to(Pose2D(-0.6, -0.6, 0.0)) < 0.25  # it did drive the square
    assert truth.distance_to(odom) < 0.01
    assert abs(truth.yaw_rad - odom.yaw_rad) < math.radians(1.0)


def drift_after_square(seed: int) -> tuple[float, float, float]:
    config = TurtleBot2Config(odometry_noise=OdometryNoiseConfig.kobuki_like())
    with Simulation(SimConfig(renderer="tiny")) as sim:
        robot = make_robot(sim, start=Pose2D(-0.6, -0.6, 0.0), seed=seed, config=config)
        drive_square(robot)
        truth, odom = robot.ground_truth_pose(), robot.odometry().pose
        return truth.distance_to(odom), odom.x_m, odom.yaw_rad


def test_noisy_odometry_drifts_reproducibly() -> None:
    first = drift_after_square(seed=3)
    assert first == drift_after_square(seed=3)
    assert first[0] > 0.005  # drift is real, centimetres over 5 m
    assert drift_after_square(seed=4) != first
