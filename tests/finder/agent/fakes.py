"""Simulator-free stand-ins for the agent's parts: a kinematic robot, scripted detector, stub maps."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from finder.agent.navigation import NavPhase, NavStep
from finder.geometry import R_BODY_OPTICAL, make_transform, rot_z
from finder.mapping.frontiers import Frontier
from finder.mapping.grid import GridSpec, OccupancyGrid
from finder.robot import DriveLimits
from finder.types import STOP, CameraIntrinsics, Detection, OdometryReading, Pose2D, RgbdFrame, VelocityCommand

ORIGIN = Pose2D(0.0, 0.0, 0.0)
INTR = CameraIntrinsics.from_fov(32, 24, math.radians(57.0), math.radians(43.0))


def frontier(x_m: float, y_m: float, value: float, robot: Pose2D = ORIGIN) -> Frontier:
    cells = np.zeros((6, 2), dtype=np.int64)
    return Frontier(x_m, y_m, cells, value, math.hypot(x_m - robot.x_m, y_m - robot.y_m))


class KinematicRobot:
    """Integrates the commanded twist exactly; frames are a flat wall at ``wall_depth_m``."""

    def __init__(self, pose: Pose2D = ORIGIN, wall_depth_m: float = 3.0) -> None:
        self.pose = pose
        self.wall_depth_m = wall_depth_m
        self._t = 0.0
        self._cmd = STOP
        self.ticks = 0
        self.bump_next = False  # the next odometry reading reports a bumper contact
        self.sticky_bump_ticks = 0  # the bumper reads pressed for this many more control ticks

    @property
    def control_period_s(self) -> float:
        return 0.1

    @property
    def limits(self) -> DriveLimits:
        return DriveLimits()

    @property
    def camera_intrinsics(self) -> CameraIntrinsics:
        return INTR

    def now_s(self) -> float:
        return self._t

    def odometry(self) -> OdometryReading:
        bumped, self.bump_next = self.bump_next or self.sticky_bump_ticks > 0, False
        return OdometryReading(self._t, self.pose, self._cmd.linear_mps, self._cmd.angular_radps, bumped)

    def capture(self) -> RgbdFrame:
        T = make_transform(rot_z(self.pose.yaw_rad) @ R_BODY_OPTICAL, (self.pose.x_m, self.pose.y_m, 0.3))
        depth = np.full((INTR.height_px, INTR.width_px), self.wall_depth_m, dtype=np.float32)
        rgb = np.zeros((INTR.height_px, INTR.width_px, 3), dtype=np.uint8)
        return RgbdFrame(self._t, rgb, depth, INTR, T, 0.4, 8.0)

    def command_velocity(self, command: VelocityCommand) -> None:
        self._cmd = command

    def tick(self) -> None:
        self.sticky_bump_ticks = max(self.sticky_bump_ticks - 1, 0)
        dt = self.control_period_s
        p = self.pose
        yaw = p.yaw_rad + self._cmd.angular_radps * dt
        self.pose = Pose2D(
            p.x_m + self._cmd.linear_mps * math.cos(yaw) * dt, p.y_m + self._cmd.linear_mps * math.sin(yaw) * dt, yaw
        )
        self._t += dt
        self.ticks += 1


class ScriptedDetector:
    """Returns ``script(frame_index)`` detections, each with ``mask`` (default: rows 8-15, columns 12-19,
    across the optical axis)."""

    def __init__(self, script: Callable[[int], Sequence[str]], mask: np.ndarray | None = None) -> None:
        self.script = script
        self.calls = 0
        self.mask = mask

    def detect(self, frame: RgbdFrame) -> list[Detection]:
        labels = self.script(self.calls)
        self.calls += 1
        mask = self.mask
        if mask is None:
            mask = np.zeros(frame.depth_m.shape, dtype=bool)
            mask[8:16, 12:20] = True
        rows, cols = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
        box = (int(cols[0]), int(rows[0]), int(cols[-1]) + 1, int(rows[-1]) + 1)
        return [Detection(label, 0.9, box, mask) for label in labels]


class ZeroScorer:
    def score(self, frame: RgbdFrame, detections: Sequence[Detection], targets: Sequence[str]) -> np.ndarray:
        return np.zeros(len(targets), dtype=np.float32)


class StubMaps:
    """The slice of FinderMaps the agent uses; frontiers come from a list the test controls."""

    def __init__(self, frontiers: list[Frontier]) -> None:
        self.spec = GridSpec.centered(10.0, 10.0, 0.1)
        self.frontier_list = frontiers
        self.targets: tuple[str, ...] = ()
        self.dropped: list[str] = []
        self.updates = 0

    def set_targets(self, targets: Sequence[str]) -> None:
        self.targets = tuple(targets)

    def drop_target(self, name: str) -> None:
        self.dropped.append(name)
        self.targets = tuple(t for t in self.targets if t != name)

    def update(
        self, frame: RgbdFrame, detections: Sequence[Detection], scores: np.ndarray, footprint: Pose2D | None = None
    ) -> None:
        self.updates += 1

    def occupancy_grid(self) -> OccupancyGrid:
        return OccupancyGrid(self.spec, np.zeros(self.spec.shape, dtype=np.int8))

    def frontiers(self, robot_pose: Pose2D) -> list[Frontier]:
        return list(self.frontier_list)


class RecordingNavigator:
    """Records goals; drives straight at the goal; fails goals listed in ``unreachable``."""

    def __init__(self, unreachable: Sequence[tuple[float, float]] = (), speed_mps: float = 0.3) -> None:
        self.goals: list[tuple[float, float]] = []
        self.within: list[float] = []  # each goal's within_m (it drives to the goal itself regardless)
        self.goal: tuple[float, float] | None = None
        self.unreachable = list(unreachable)
        self.speed_mps = speed_mps

    def set_goal(self, goal_xy_m: tuple[float, float], within_m: float = 0.0) -> None:
        self.goal = goal_xy_m
        self.goals.append(goal_xy_m)
        self.within.append(within_m)

    def clear_goal(self) -> None:
        self.goal = None

    def step(self, odom: OdometryReading, grid: OccupancyGrid, now_s: float) -> NavStep:
        if self.goal is None:
            return NavStep(NavPhase.IDLE, STOP)
        if any(math.dist(self.goal, u) < 1e-6 for u in self.unreachable):
            return NavStep(NavPhase.FAILED, STOP, "no_path")
        p = odom.pose
        dx, dy = self.goal[0] - p.x_m, self.goal[1] - p.y_m
        if math.hypot(dx, dy) < 0.2:
            return NavStep(NavPhase.REACHED, STOP)
        err = math.remainder(math.atan2(dy, dx) - p.yaw_rad, 2 * math.pi)
        if abs(err) > 0.3:
            return NavStep(NavPhase.ACTIVE, VelocityCommand(0.0, 3.0 * err))
        return NavStep(NavPhase.ACTIVE, VelocityCommand(self.speed_mps, 3.0 * err))
