"""The navigation interface the agent drives, and a small fallback navigator (A* + pure pursuit).

The agent needs only :class:`GoalNavigator`: set a goal, then call ``step`` once per control tick
with odometry and the current occupancy grid; each call returns a :class:`NavStep` with the
velocity to command and whether the goal is still being pursued, reached, or failed (a typed
outcome, never an exception). :class:`PursuitNavigator` is a compact implementation over the
grid A* of :mod:`finder.planning.astar`: it replans at ``replan_period_s`` and follows the path
with a rotate-then-drive pure-pursuit law.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from finder.errors import ConfigError
from finder.geometry import wrap_angle
from finder.mapping.grid import OccupancyGrid
from finder.planning.astar import AStarConfig, AStarPlanner
from finder.planning.result import FloatArray
from finder.types import STOP, OdometryReading, VelocityCommand

XY = tuple[float, float]


class NavPhase(enum.Enum):
    IDLE = "idle"
    ACTIVE = "active"
    REACHED = "reached"
    FAILED = "failed"


@dataclass(frozen=True)
class NavStep:
    phase: NavPhase
    command: VelocityCommand
    reason: str = ""


class GoalNavigator(Protocol):
    def set_goal(self, goal_xy_m: XY) -> None: ...

    def clear_goal(self) -> None: ...

    def step(self, odom: OdometryReading, grid: OccupancyGrid, now_s: float) -> NavStep: ...


@dataclass(frozen=True)
class PursuitConfig:
    planner: AStarConfig = field(default_factory=AStarConfig)
    goal_tolerance_m: float = 0.3
    replan_period_s: float = 1.0
    lookahead_m: float = 0.4
    max_linear_mps: float = 0.3
    max_angular_radps: float = 1.0
    turn_in_place_rad: float = 0.7  # rotate without driving while the heading error exceeds this
    heading_gain: float = 1.5
    max_consecutive_failures: int = 2

    def __post_init__(self) -> None:
        for name in ("goal_tolerance_m", "replan_period_s", "lookahead_m", "max_linear_mps", "max_angular_radps"):
            if not getattr(self, name) > 0.0:
                raise ConfigError(f"PursuitConfig.{name} must be positive")
        if self.max_consecutive_failures < 1:
            raise ConfigError("PursuitConfig.max_consecutive_failures must be >= 1")


class PursuitNavigator:
    """Replanning grid A* and pure pursuit; see the module docstring."""

    def __init__(self, config: PursuitConfig | None = None) -> None:
        self.config = config or PursuitConfig()
        self._planner = AStarPlanner(self.config.planner)
        self._goal: XY | None = None
        self._path: FloatArray | None = None
        self._planned_at_s = -math.inf
        self._failures = 0

    @property
    def goal(self) -> XY | None:
        return self._goal

    @property
    def path_xy_m(self) -> FloatArray | None:
        return self._path

    def set_goal(self, goal_xy_m: XY) -> None:
        self._goal = (float(goal_xy_m[0]), float(goal_xy_m[1]))
        self._path = None
        self._planned_at_s = -math.inf
        self._failures = 0

    def clear_goal(self) -> None:
        self._goal = None
        self._path = None

    def step(self, odom: OdometryReading, grid: OccupancyGrid, now_s: float) -> NavStep:
        if self._goal is None:
            return NavStep(NavPhase.IDLE, STOP)
        pose = odom.pose
        if math.hypot(self._goal[0] - pose.x_m, self._goal[1] - pose.y_m) <= self.config.goal_tolerance_m:
            return self._finish(NavPhase.REACHED, "within tolerance of the goal")
        if self._path is None or now_s - self._planned_at_s >= self.config.replan_period_s:
            result = self._planner.plan(grid, pose, self._goal)
            self._planned_at_s = now_s
            if not result.ok:
                self._failures += 1
                if self._failures >= self.config.max_consecutive_failures or self._path is None:
                    return self._finish(NavPhase.FAILED, result.reason.value)
            else:
                self._failures = 0
                self._path = result.path_xy_m
                if result.goal_projected and len(self._path) > 0:
                    end = self._path[-1]
                    if math.hypot(end[0] - pose.x_m, end[1] - pose.y_m) <= self.config.goal_tolerance_m:
                        return self._finish(NavPhase.REACHED, "at the reachable point nearest the goal")
        assert self._path is not None
        end = self._path[-1]
        if math.hypot(end[0] - pose.x_m, end[1] - pose.y_m) <= self.config.goal_tolerance_m:
            return self._finish(NavPhase.REACHED, "at the end of the path")
        return NavStep(NavPhase.ACTIVE, self._pursue(pose.x_m, pose.y_m, pose.yaw_rad))

    def _finish(self, phase: NavPhase, reason: str) -> NavStep:
        self.clear_goal()
        return NavStep(phase, STOP, reason)

    def _pursue(self, x_m: float, y_m: float, yaw_rad: float) -> VelocityCommand:
        assert self._path is not None
        cfg = self.config
        path = self._path
        d = np.hypot(path[:, 0] - x_m, path[:, 1] - y_m)
        nearest = int(np.argmin(d))
        ahead = np.flatnonzero(d[nearest:] >= cfg.lookahead_m)
        target = path[nearest + int(ahead[0])] if ahead.size else path[-1]
        error = wrap_angle(math.atan2(target[1] - y_m, target[0] - x_m) - yaw_rad)
        angular = float(np.clip(cfg.heading_gain * error, -cfg.max_angular_radps, cfg.max_angular_radps))
        if abs(error) > cfg.turn_in_place_rad:
            return VelocityCommand(0.0, angular)
        linear = cfg.max_linear_mps * math.cos(error) * (1.0 - abs(error) / (cfg.turn_in_place_rad + 1e-9) * 0.5)
        return VelocityCommand(max(0.0, linear), angular)
