"""The navigation interface the agent drives, over the planning stack's :class:`Navigator`.

The agent needs only :class:`GoalNavigator`: set a goal, then call ``step`` once per control tick
with odometry and the current occupancy grid; each call returns a :class:`NavStep` with the
velocity to command and whether the goal is still being pursued, reached, or failed (a typed
outcome, never an exception). :class:`PlannedNavigator` adapts
:class:`finder.planning.navigator.Navigator` (a global planner + the dynamic-window controller +
recoveries) to it; :func:`make_planner` builds the global planner of a profile. A
:class:`BumperLayer` remembers where the bumper was pressed and marks those spots as obstacles
in the grid the navigator plans on (the ROS bumper costmap layer): low or overhanging parts
that the depth camera cannot see are then avoided instead of being hit again.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, Protocol

import numpy as np

from finder.errors import ConfigError
from finder.footprint import TURTLEBOT2
from finder.mapping.grid import OCCUPIED, OccupancyGrid
from finder.planning.astar import AStarPlanner
from finder.planning.costmap import CostmapConfig
from finder.planning.dwa import DwaConfig
from finder.planning.fallback import FallbackPlanner
from finder.planning.navigator import ClearCallback, Navigator, NavigatorConfig, NavState
from finder.planning.ompl_planner import OmplConfig, OmplPlanner
from finder.planning.recovery import RecoveryConfig, RecoveryMode
from finder.planning.result import GlobalPlanner
from finder.types import STOP, OdometryReading, Pose2D, VelocityCommand

XY = tuple[float, float]
NavPhase = NavState  # the agent reads the planning stack's states as they are
PlannerName = Literal["ompl", "astar"]


@dataclass(frozen=True)
class NavStep:
    phase: NavPhase
    command: VelocityCommand
    reason: str = ""


class GoalNavigator(Protocol):
    def set_goal(self, goal_xy_m: XY, within_m: float = 0.0) -> None:
        """``within_m`` > 0: coming within that (Euclidean) distance of the goal reaches it; the path ends
        at a seen cell. Called again with a goal moved a little, it keeps the path and judges reach to it."""
        ...

    def clear_goal(self) -> None: ...

    def step(self, odom: OdometryReading, grid: OccupancyGrid, now_s: float) -> NavStep: ...


@dataclass(frozen=True)
class BumperLayerConfig:
    contact_ahead_m: float = TURTLEBOT2.bumper_contact_m  # the contact point (0.22 m) at the bumper's bearing
    mark_radius_m: float = 0.08
    max_marks: int = 200  # oldest marks are forgotten first
    memory_s: float = 30.0  # a mark expires (a guessed contact point must not close a doorway for good)

    def __post_init__(self) -> None:
        if self.contact_ahead_m < 0.0 or not self.mark_radius_m > 0.0 or self.max_marks < 1:
            raise ConfigError("BumperLayerConfig needs contact_ahead_m >= 0, mark_radius_m > 0, max_marks >= 1")
        if not self.memory_s > 0.0:
            raise ConfigError("BumperLayerConfig.memory_s must be positive")


class BumperLayer:
    """Contact points felt by the bumper, overlaid on occupancy grids as obstacles."""

    def __init__(self, config: BumperLayerConfig | None = None) -> None:
        self.config = config or BumperLayerConfig()
        self._marks: list[tuple[XY, float]] = []  # (point, stamp)

    @property
    def marks(self) -> tuple[XY, ...]:
        return tuple(xy for xy, _ in self._marks)

    def record(self, pose: Pose2D, bearing_rad: float = 0.0, now_s: float = 0.0) -> XY:
        """A bumper press at ``bearing_rad`` in the robot frame (the bumper is at the front, whichever
        way the robot was moving); returns the mark."""
        ahead, heading = self.config.contact_ahead_m, pose.yaw_rad + bearing_rad
        mark = (pose.x_m + ahead * math.cos(heading), pose.y_m + ahead * math.sin(heading))
        self._marks = [*self._marks, (mark, now_s)][-self.config.max_marks :]
        return mark

    def overlay(self, grid: OccupancyGrid, now_s: float = 0.0) -> OccupancyGrid:
        """``grid`` with the disc of every mark younger than ``memory_s`` set occupied (input unchanged)."""
        self._marks = [(xy, t) for xy, t in self._marks if now_s - t <= self.config.memory_s]
        if not self._marks:
            return grid
        spec, r_m = grid.spec, self.config.mark_radius_m
        data = np.array(grid.data, copy=True)
        n = math.ceil(r_m / spec.resolution_m)
        offsets = np.arange(-n, n + 1)
        dr, dc = np.meshgrid(offsets, offsets, indexing="ij")
        keep = np.hypot(dr, dc) * spec.resolution_m <= r_m
        dr, dc = dr[keep], dc[keep]
        for (x, y), _ in self._marks:
            r0, c0 = (int(v) for v in spec.world_to_cell(x, y))
            rows, cols = r0 + dr, c0 + dc
            inside = (rows >= 0) & (rows < spec.height_cells) & (cols >= 0) & (cols < spec.width_cells)
            data[rows[inside], cols[inside]] = OCCUPIED
        return OccupancyGrid(spec, data)


def turtlebot2_navigation() -> NavigatorConfig:
    """The TurtleBot2 with its Kinect (:data:`finder.footprint.TURTLEBOT2`): the body is a 0.176 m disc
    but the Kinect's rear corners sweep 0.207 m when it turns, so the controller keeps 0.21 m and the
    planner inflates by 0.25 m (the TurtleBot navigation stack's robot_radius is 0.20 m for the same reason)."""
    return NavigatorConfig(
        costmap=CostmapConfig(inflation_radius_m=TURTLEBOT2.planner_inflation_m),
        dwa=DwaConfig(robot_radius_m=TURTLEBOT2.controller_radius_m),
        # What stops the robot is most often unseen space beside it (the Kinect sees 57 deg, and
        # nothing below 0.8 m): it turns to look at what holds it, up to three times. Stuck for
        # other reasons, most often creeping at a door frame it approached askew, it backs half a
        # metre away (facing unseen space on the path, if any, to bring it into view), then looks
        # around, then clears.
        recovery=RecoveryConfig(
            stuck_timeout_s=4.0,
            back_up_m=0.5,
            behaviour_timeout_s=15.0,
            max_recoveries=6,
            rotate_speed_radps=1.0,  # the Kobuki's limit: a full look-around in 6.3 s
            max_looks=3,
            sequence=(RecoveryMode.BACK_UP, RecoveryMode.ROTATE, RecoveryMode.CLEAR),
        ),
    )


def make_planner(name: PlannerName, rng: np.random.Generator, ompl: OmplConfig | None = None) -> GlobalPlanner:
    """``ompl``: RRT-Connect (best of 3) with A* when OMPL times out; ``astar``: grid A* (the paper's robot)."""
    if name == "ompl":
        return FallbackPlanner(OmplPlanner(ompl or OmplConfig(), rng), AStarPlanner())
    if name == "astar":
        return AStarPlanner()
    raise ConfigError(f"planner must be 'ompl' or 'astar', got {name!r}")


class PlannedNavigator:
    """:class:`GoalNavigator` over a :class:`Navigator`; remembers the clock for ``set_goal``."""

    def __init__(self, navigator: Navigator) -> None:
        self.navigator = navigator
        self._now_s = 0.0
        self._path: np.ndarray | None = None

    @classmethod
    def build(
        cls, planner: GlobalPlanner, config: NavigatorConfig | None = None, on_clear: ClearCallback | None = None
    ) -> PlannedNavigator:
        return cls(Navigator(planner, config, on_clear))

    @property
    def path_xy_m(self) -> np.ndarray | None:
        return self._path

    def set_goal(self, goal_xy_m: XY, within_m: float = 0.0) -> None:
        self.navigator.set_goal(goal_xy_m, self._now_s, within_m)
        self._path = None

    def clear_goal(self) -> None:
        self.navigator.cancel()
        self._path = None

    def step(self, odom: OdometryReading, grid: OccupancyGrid, now_s: float) -> NavStep:
        self._now_s = now_s
        status = self.navigator.step(odom, grid, now_s)
        self._path = status.path_xy_m
        if status.state is NavState.FAILED:
            cause = status.plan_failure or status.failure
            reason = cause.value if cause is not None else ""
            self.navigator.cancel()
            return NavStep(NavState.FAILED, STOP, reason)
        if status.state is NavState.REACHED:
            self.navigator.cancel()
        return NavStep(status.state, status.command)
