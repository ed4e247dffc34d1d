"""Wheel odometry: exact arcs, the noise-off square, reproducible drift."""

from __future__ import annotations

import math

import numpy as np
import pytest

from finder.types import Pose2D, VelocityCommand
from twin.sim.odometry import OdometryNoiseConfig, WheelGeometry, WheelOdometry, arc_displacement
from twin.sim.robot import TurtleBot2
from twin.sim.robot_config import TurtleBot2Config
from twin.sim.sim_config import SimConfig
from twin.sim.simulation import Simulation

from .helpers import make_robot
from .test_drive import run

pytestmark = pytest.mark.sim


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


def test_the_heading_comes_from_the_gyro_so_wheel_slip_in_a_turn_does_not_turn_it() -> None:
    # The wheels spin +-1 rad (a turn of 2 r / b = 0.304 rad by the encoders) while the body, slipping,
    # turns 0.2 rad: kobuki_node's heading follows the gyro, the wheels-only one the encoders.
    gyro = WheelOdometry(WheelGeometry(), OdometryNoiseConfig(), np.random.default_rng(0), Pose2D(0.0, 0.0, 0.0))
    gyro.update(-1.0, 1.0, 0.1, true_dyaw_rad=0.2)
    assert gyro.pose.yaw_rad == pytest.approx(0.2)
    wheels = WheelOdometry(WheelGeometry(), OdometryNoiseConfig(heading_from_gyro=False), np.random.default_rng(0),
                           Pose2D(0.0, 0.0, 0.0))
    wheels.update(-1.0, 1.0, 0.1, true_dyaw_rad=0.2)
    assert wheels.pose.yaw_rad == pytest.approx(2 * 0.035 / 0.23)


def test_a_gyro_bias_turns_the_heading_of_a_robot_standing_still() -> None:
    noise = OdometryNoiseConfig(gyro_bias_std_radps=0.01)
    odom = WheelOdometry(WheelGeometry(), noise, np.random.default_rng(1), Pose2D(0.0, 0.0, 0.0))
    bias = 0.01 * np.random.default_rng(1).standard_normal(4)[3]  # drawn after the wheel radii and separation
    for _ in range(100):  # 10 s
        odom.update(0.0, 0.0, 0.1, true_dyaw_rad=0.0)
    assert odom.pose.yaw_rad == pytest.approx(10.0 * bias)
    assert (odom.pose.x_m, odom.pose.y_m) == (0.0, 0.0)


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
