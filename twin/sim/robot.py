"""The simulated TurtleBot2: velocity-level differential drive, wheel odometry, bumper, Kinect.

Implements ``finder.robot.Robot``. The method sees odometry-posed frames only; the true pose is
available to the evaluator through ``ground_truth_pose`` and is never part of the Protocol.
"""

from __future__ import annotations

import math

import numpy as np
import pybullet as pb

from finder.geometry import FloatArray, invert_transform, make_transform, wrap_angle
from finder.robot import DriveLimits
from finder.types import CameraIntrinsics, OdometryReading, Pose2D, RgbdFrame, VelocityCommand
from robots import turtlebot2_urdf
from twin.sim.kinect import Kinect, KinectCapture
from twin.sim.odometry import WheelGeometry, WheelOdometry
from twin.sim.robot_config import TurtleBot2Config
from twin.sim.simulation import Simulation

WHEEL_JOINTS = ("wheel_left_joint", "wheel_right_joint")
CASTER_LINKS = ("caster_front_link", "caster_back_link")
OPTICAL_LINK = "camera_rgb_optical_frame"
BUMPER_CENTRE_HALF_RAD = math.radians(30.0)  # the centre segment spans +-30 deg, the side ones 30-90 deg
BUMPER_SIDE_RAD = math.radians(60.0)
# Spawned this far above the floor and settled: starting in exact zero-distance contact with every
# wheel and caster can leave Bullet's multibody jammed (seen for some start poses).
SPAWN_HEIGHT_M = 0.002


def _clamp(value: float, bound: float) -> float:
    """``value`` limited to [-bound, bound] (plain floats: this runs at every physics step)."""
    return min(max(float(value), -bound), bound)


def clip_command(command: VelocityCommand, limits: DriveLimits) -> VelocityCommand:
    return VelocityCommand(
        _clamp(command.linear_mps, limits.max_linear_mps), _clamp(command.angular_radps, limits.max_angular_radps)
    )


def ramp_toward(current: VelocityCommand, target: VelocityCommand, limits: DriveLimits, dt_s: float) -> VelocityCommand:
    """Move ``current`` toward ``target`` within the acceleration limits over ``dt_s``."""
    dv = limits.max_linear_accel_mps2 * dt_s
    dw = limits.max_angular_accel_radps2 * dt_s
    return VelocityCommand(
        current.linear_mps + _clamp(target.linear_mps - current.linear_mps, dv),
        current.angular_radps + _clamp(target.angular_radps - current.angular_radps, dw),
    )


def wheel_speeds_radps(command: VelocityCommand, wheels: WheelGeometry) -> tuple[float, float]:
    """(left, right) wheel angular speeds for a body twist: w = (v -/+ omega * b/2) / r."""
    half = wheels.separation_m / 2.0
    left = (command.linear_mps - command.angular_radps * half) / wheels.radius_m
    right = (command.linear_mps + command.angular_radps * half) / wheels.radius_m
    return left, right


class TurtleBot2:
    """One TurtleBot2 in a ``Simulation``."""

    def __init__(
        self,
        sim: Simulation,
        rng: np.random.Generator,
        start: Pose2D,
        config: TurtleBot2Config | None = None,
        ground_body_ids: frozenset[int] = frozenset(),
    ) -> None:
        self.sim = sim
        self.config = config or TurtleBot2Config()
        self._client = sim.client_id
        self.body_id = pb.loadURDF(
            str(turtlebot2_urdf()),
            basePosition=(start.x_m, start.y_m, SPAWN_HEIGHT_M),
            baseOrientation=pb.getQuaternionFromEuler((0.0, 0.0, start.yaw_rad)),
            flags=pb.URDF_USE_INERTIA_FROM_FILE,
            physicsClientId=self._client,
        )
        self._links = self._link_indices()
        self._wheel_joints = [self._links[name.replace("_joint", "_link")] for name in WHEEL_JOINTS]
        self._set_dynamics()
        self.ground_body_ids = ground_body_ids
        self._T_footprint_optical = self._mount_transform()
        self._target = self._applied = VelocityCommand(0.0, 0.0)
        self._bumper, self._bumper_bearing = False, 0.0
        self.contact_ticks = 0  # control ticks spent touching anything but the floor
        self.contacts = 0  # separate contacts: ticks that touch after one that did not
        self._touching = False
        self.kinect = Kinect(sim, self.config.kinect, np.random.default_rng(rng.integers(2**63)))
        self._odometry_rng = np.random.default_rng(rng.integers(2**63))
        self.reset(start)

    # -- set-up ---------------------------------------------------------------------------
    def _link_indices(self) -> dict[str, int]:
        links = {"base_footprint": -1}
        for j in range(pb.getNumJoints(self.body_id, physicsClientId=self._client)):
            info = pb.getJointInfo(self.body_id, j, physicsClientId=self._client)
            links[info[12].decode()] = j
        return links

    def _set_dynamics(self) -> None:
        for j in self._wheel_joints:
            pb.changeDynamics(
                self.body_id,
                j,
                lateralFriction=self.config.wheel_friction,
                rollingFriction=0.0,
                spinningFriction=0.0,
                physicsClientId=self._client,
            )
        for name in CASTER_LINKS:
            pb.changeDynamics(
                self.body_id,
                self._links[name],
                lateralFriction=0.0,
                rollingFriction=0.0,
                spinningFriction=0.0,
                contactStiffness=self.config.caster_contact_stiffness,
                contactDamping=self.config.caster_contact_damping,
                physicsClientId=self._client,
            )

    def _mount_transform(self) -> FloatArray:
        """``T_base_footprint_optical`` from the URDF's kinematic chain."""
        state = pb.getLinkState(
            self.body_id, self._links[OPTICAL_LINK], computeForwardKinematics=True, physicsClientId=self._client
        )
        return invert_transform(self._true_T_world_footprint()) @ _pose_matrix(state[4], state[5])

    def link_index(self, name: str) -> int:
        return self._links[name]

    @property
    def T_footprint_optical(self) -> FloatArray:
        """The Kinect's mount: ``base_footprint`` -> ``camera_rgb_optical_frame`` (a copy)."""
        return self._T_footprint_optical.copy()

    # -- Robot Protocol ---------------------------------------------------------------------
    @property
    def control_period_s(self) -> float:
        return self.sim.config.control_dt_s

    @property
    def limits(self) -> DriveLimits:
        return self.config.limits

    @property
    def camera_intrinsics(self) -> CameraIntrinsics:
        return self.kinect.intrinsics

    def now_s(self) -> float:
        return self.sim.time_s

    def odometry(self) -> OdometryReading:
        return OdometryReading(
            stamp_s=self.sim.time_s,
            pose=self._odometry.pose,
            linear_mps=self._odometry.linear_mps,
            angular_radps=self._odometry.angular_radps,
            bumper_pressed=self._bumper,
            bumper_bearing_rad=self._bumper_bearing,
        )

    def capture(self) -> RgbdFrame:
        return self.capture_with_truth().frame

    def command_velocity(self, command: VelocityCommand) -> None:
        self._target = clip_command(command, self.config.limits)

    def tick(self) -> None:
        dt = self.sim.config.physics_dt_s
        for _ in range(self.sim.config.substeps_per_control):
            if self._applied != self._target:  # once there, the motors keep their last targets
                applied = ramp_toward(self._applied, self._target, self.config.limits, dt)
                if applied != self._applied:
                    self._applied = applied
                    self._drive_wheels(applied)
            self.sim.step_physics()
            self._integrate_odometry(dt)
        touching, bumper = self._contacts()
        self._bumper, self._bumper_bearing = bumper is not None, bumper or 0.0
        self.contact_ticks += int(touching)
        self.contacts += int(touching and not self._touching)
        self._touching = touching

    # -- twin-only accessors (evaluator, tests) ----------------------------------------------
    def capture_with_truth(self) -> KinectCapture:
        T_world_optical_true = self._true_T_world_footprint() @ self._T_footprint_optical
        T_world_optical_odom = self._odometry.pose.as_matrix() @ self._T_footprint_optical
        return self.kinect.capture(T_world_optical_true, self.sim.time_s, T_world_optical_odom)

    def ground_truth_pose(self) -> Pose2D:
        position, orientation = pb.getBasePositionAndOrientation(self.body_id, physicsClientId=self._client)
        yaw = pb.getEulerFromQuaternion(orientation)[2]
        return Pose2D(float(position[0]), float(position[1]), float(yaw))

    @property
    def applied_command(self) -> VelocityCommand:
        """The velocity after acceleration limiting, as sent to the wheels."""
        return self._applied

    def reset(self, pose: Pose2D) -> None:
        """Place the robot at rest at ``pose``; odometry restarts there with fresh systematic errors."""
        pb.resetBasePositionAndOrientation(
            self.body_id,
            (pose.x_m, pose.y_m, SPAWN_HEIGHT_M),
            pb.getQuaternionFromEuler((0.0, 0.0, pose.yaw_rad)),
            physicsClientId=self._client,
        )
        pb.resetBaseVelocity(self.body_id, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), physicsClientId=self._client)
        for j in self._wheel_joints:
            pb.resetJointState(self.body_id, j, 0.0, 0.0, physicsClientId=self._client)
        self._target = VelocityCommand(0.0, 0.0)
        self._applied = VelocityCommand(0.0, 0.0)
        self._drive_wheels(self._applied)
        self._wheel_angles = self._read_wheel_angles()
        self._gyro_yaw = pose.yaw_rad
        self._odometry = WheelOdometry(self.config.wheels, self.config.odometry_noise, self._odometry_rng, pose)
        self._bumper, self._bumper_bearing = False, 0.0
        self.contact_ticks = self.contacts = 0
        self._touching = False

    # -- internals -----------------------------------------------------------------------------
    def _drive_wheels(self, command: VelocityCommand) -> None:
        left, right = wheel_speeds_radps(command, self.config.wheels)
        torque = self.config.max_wheel_torque_nm
        pb.setJointMotorControlArray(
            self.body_id,
            self._wheel_joints,
            pb.VELOCITY_CONTROL,
            targetVelocities=[left, right],
            forces=[torque, torque],
            physicsClientId=self._client,
        )

    def _read_wheel_angles(self) -> tuple[float, float]:
        states = pb.getJointStates(self.body_id, self._wheel_joints, physicsClientId=self._client)
        return float(states[0][0]), float(states[1][0])

    def _integrate_odometry(self, dt_s: float) -> None:
        left, right = self._read_wheel_angles()
        x, y, z, w = pb.getBasePositionAndOrientation(self.body_id, physicsClientId=self._client)[1]
        yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))  # what the gyro turns with
        dyaw = wrap_angle(yaw - self._gyro_yaw)
        self._odometry.update(left - self._wheel_angles[0], right - self._wheel_angles[1], dt_s, dyaw)
        self._wheel_angles, self._gyro_yaw = (left, right), yaw

    def _contacts(self) -> tuple[bool, float | None]:
        """(touching anything but the floor, the bearing of the bumper segment pressed or None).

        The Kobuki's bumper covers the front 180 degrees in three segments (right, centre, left,
        reported as -60, 0 and +60 degrees); a contact behind, e.g. the Kinect backing into a wall,
        is counted but not felt. With several, the contact nearest straight ahead decides."""
        contacts = [
            c for c in pb.getContactPoints(bodyA=self.body_id, physicsClientId=self._client)
            if c[2] not in self.ground_body_ids and c[2] != self.body_id
        ]
        if not contacts:
            return False, None
        T = self._true_T_world_footprint()
        yaw = math.atan2(T[1, 0], T[0, 0])
        bearings = [wrap_angle(math.atan2(c[5][1] - T[1, 3], c[5][0] - T[0, 3]) - yaw) for c in contacts]
        front = [b for b in bearings if abs(b) < math.pi / 2]
        if not front:
            return True, None
        nearest = min(front, key=abs)
        return True, 0.0 if abs(nearest) <= BUMPER_CENTRE_HALF_RAD else math.copysign(BUMPER_SIDE_RAD, nearest)

    def _true_T_world_footprint(self) -> FloatArray:
        position, orientation = pb.getBasePositionAndOrientation(self.body_id, physicsClientId=self._client)
        return _pose_matrix(position, orientation)


def _pose_matrix(position: tuple[float, ...], quaternion_xyzw: tuple[float, ...]) -> FloatArray:
    rotation = np.array(pb.getMatrixFromQuaternion(quaternion_xyzw), dtype=np.float64).reshape(3, 3)
    return make_transform(rotation, np.array(position, dtype=np.float64))
