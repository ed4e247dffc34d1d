"""Velocity-level differential drive: distances, turns, limits and the rate check."""

from __future__ import annotations

import math

import numpy as np
import pytest

from finder.errors import ConfigError
from finder.robot import DriveLimits
from finder.types import Pose2D, VelocityCommand
from twin.sim.odometry import WheelGeometry
from twin.sim.robot import TurtleBot2, clip_command, ramp_toward, wheel_speeds_radps
from twin.sim.sim_config import SimConfig
from twin.sim.simulation import Simulation

from .helpers import make_robot

pytestmark = pytest.mark.sim


def run(robot: TurtleBot2, command: VelocityCommand, duration_s: float) -> None:
    robot.command_velocity(command)
    for _ in range(round(duration_s / robot.control_period_s)):
        robot.tick()


def test_wheel_speeds_follow_the_kinematics() -> None:
    left, right = wheel_speeds_radps(VelocityCommand(0.35, 1.0), WheelGeometry())
    assert left == pytest.approx((0.35 - 0.115) / 0.035)
    assert right == pytest.approx((0.35 + 0.115) / 0.035)


def test_clip_and_ramp_hand_computed() -> None:
    limits = DriveLimits()
    assert clip_command(VelocityCommand(2.0, -10.0), limits) == VelocityCommand(0.7, -math.pi)
    step = ramp_toward(VelocityCommand(0.0, 0.0), VelocityCommand(0.3, 1.0), limits, 0.1)
    assert step.linear_mps == pytest.approx(0.05) and step.angular_radps == pytest.approx(0.2)
    assert ramp_toward(VelocityCommand(0.29, 0.0), VelocityCommand(0.3, 0.0), limits, 0.1).linear_mps == 0.3


def test_straight_line_distance(sim: Simulation) -> None:
    robot = make_robot(sim)
    run(robot, VelocityCommand(0.3, 0.0), 2.0)
    run(robot, VelocityCommand(0.0, 0.0), 1.5)  # ramp down: the symmetric ramps keep the integral at 0.6 m
    pose = robot.ground_truth_pose()
    assert pose.x_m == pytest.approx(0.60, abs=0.03)
    assert abs(pose.y_m) < 0.01 and abs(pose.yaw_rad) < math.radians(1.0)


def test_quarter_turn_in_place(sim: Simulation) -> None:
    robot = make_robot(sim)
    run(robot, VelocityCommand(0.0, math.pi / 2 / 1.6), 1.6)
    run(robot, VelocityCommand(0.0, 0.0), 1.0)
    pose = robot.ground_truth_pose()
    assert abs(math.degrees(pose.yaw_rad) - 90.0) < 3.0
    assert math.hypot(pose.x_m, pose.y_m) < 0.01


def test_limits_and_acceleration_hold_in_the_twin(sim: Simulation) -> None:
    robot = make_robot(sim)
    robot.command_velocity(VelocityCommand(5.0, 0.0))
    robot.tick()
    assert robot.applied_command.linear_mps == pytest.approx(0.05)  # 0.5 m/s^2 over 0.1 s
    for _ in range(30):
        robot.tick()
    assert robot.applied_command.linear_mps == pytest.approx(0.7)
    assert robot.odometry().linear_mps == pytest.approx(0.7, abs=0.02)


def test_control_period_must_be_whole_physics_steps() -> None:
    with pytest.raises(ConfigError, match="whole number"):
        SimConfig(physics_hz=240.0, control_hz=7.0)
    assert SimConfig(physics_hz=240.0, control_hz=3.0).substeps_per_control == 80


def test_bumper_reports_wall_contact(sim: Simulation) -> None:
    robot = make_robot(sim, start=Pose2D(0.0, 0.0, 0.0), room_m=2.0)  # wall 1 m ahead
    run(robot, VelocityCommand(0.3, 0.0), 5.0)
    assert robot.odometry().bumper_pressed and robot.odometry().bumper_bearing_rad == 0.0  # the centre bumper
    assert robot.contact_ticks > 0
    assert robot.ground_truth_pose().x_m < 1.0 - 0.17


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_a_wall_met_at_an_angle_presses_the_bumper_on_that_side(sim: Simulation, side: float) -> None:
    # Heading 45 degrees off the wall at y = +-1 (left or right of the robot), well short of a corner.
    robot = make_robot(sim, start=Pose2D(-0.5, 0.0, side * math.radians(45.0)), room_m=2.0)
    robot.command_velocity(VelocityCommand(0.2, 0.0))
    for _ in range(100):  # until the first press (pushing on, the robot turns to face the wall)
        robot.tick()
        if robot.odometry().bumper_pressed:
            break
    odom = robot.odometry()
    assert odom.bumper_pressed and odom.bumper_bearing_rad == pytest.approx(side * math.radians(60.0))


def test_a_contact_behind_is_counted_but_not_felt_by_the_front_bumper(sim: Simulation) -> None:
    robot = make_robot(sim, start=Pose2D(0.0, 0.0, math.pi), room_m=2.0)  # wall 1 m behind
    run(robot, VelocityCommand(-0.2, 0.0), 7.0)
    assert robot.contact_ticks > 0  # the Kinect's rear reached the wall
    assert not robot.odometry().bumper_pressed  # the Kobuki's bumper covers the front half only


def test_robot_moves_from_any_start_pose(sim: Simulation) -> None:
    """Regression: spawned in exact zero-distance contact, some poses left Bullet's multibody jammed."""
    robot = make_robot(sim, room_m=30.0)
    rng = np.random.default_rng(5)
    poses = [Pose2D(6.775, 1.3250000000000002, -2.220139222609621)]  # the pose that jammed
    poses += [Pose2D(float(x), float(y), float(a)) for x, y, a in rng.uniform((-8, -8, -3.14), (8, 8, 3.14), (20, 3))]
    for pose in poses:
        robot.reset(pose)
        run(robot, VelocityCommand(0.2, 0.0), 2.0)
        assert robot.ground_truth_pose().distance_to(pose) > 0.25, f"robot did not move from {pose}"


def test_robot_drives_through_a_doorway_of_a_generated_house() -> None:
    """Regression: room floors stopped at their walls, so door openings were gaps that swallowed a wheel."""
    from twin.sim.world_builder import spawn_world
    from worlds.assets.catalog import load_catalog
    from worlds.generator import generate_world

    catalog = load_catalog("primitive")
    world = generate_world(11, None, catalog)
    with Simulation(SimConfig(renderer="tiny")) as sim:
        spawned = spawn_world(world, sim.client_id, catalog=catalog)
        start = Pose2D(4.875, 8.975, 2.135426802495366)  # the start of episode (world 11, seed 0): in a doorway
        robot = TurtleBot2(sim, np.random.default_rng(0), start, ground_body_ids=frozenset(spawned.floor_body_ids))
        run(robot, VelocityCommand(0.0, 0.0), 0.5)
        run(robot, VelocityCommand(0.0, 1.0), 1.0)
        assert abs(robot.ground_truth_pose().yaw_rad - start.yaw_rad) > 0.5  # wheels loaded: it turns


def _normal_forces(robot: TurtleBot2) -> dict[str, float]:
    """Normal force (N) per link touching anything, summed over its contact points."""
    import pybullet as pb

    cid = robot.sim.client_id
    names = {-1: "base_link"} | {
        j: pb.getJointInfo(robot.body_id, j, physicsClientId=cid)[12].decode()
        for j in range(pb.getNumJoints(robot.body_id, physicsClientId=cid))
    }
    out: dict[str, float] = {}
    for cp in pb.getContactPoints(bodyA=robot.body_id, physicsClientId=cid):
        out[names[cp[3]]] = out.get(names[cp[3]], 0.0) + cp[9]
    return out


def test_the_wheels_carry_the_robot_even_from_a_flush_start(sim: Simulation) -> None:
    """Regression: with four rigid contacts flush on the floor the solver could put the whole weight on
    the frictionless casters, the wheels spinning unloaded (val house 12 after a graze: 520 decisions in
    place). Placed in exact zero-distance contact (no settling drop), 2 of these 41 poses did that with
    rigid casters; with their contact a stiff spring the wheels always hold most of the weight and the
    robot drives off."""
    import pybullet as pb

    robot = make_robot(sim, room_m=30.0)
    rng = np.random.default_rng(5)
    poses = [Pose2D(6.775, 1.3250000000000002, -2.220139222609621)]
    poses += [Pose2D(float(x), float(y), float(a)) for x, y, a in rng.uniform((-8, -8, -3.14), (8, 8, 3.14), (40, 3))]
    for pose in poses:
        robot.reset(pose)
        pb.resetBasePositionAndOrientation(robot.body_id, (pose.x_m, pose.y_m, 0.0),
                                          pb.getQuaternionFromEuler((0.0, 0.0, pose.yaw_rad)),
                                          physicsClientId=robot.sim.client_id)
        run(robot, VelocityCommand(0.2, 0.0), 2.0)
        forces = _normal_forces(robot)
        wheels = forces.get("wheel_left_link", 0.0) + forces.get("wheel_right_link", 0.0)
        assert wheels >= 0.8 * sum(forces.values()), (pose, forces)
        assert robot.ground_truth_pose().distance_to(pose) > 0.25, f"robot did not move from {pose}"
