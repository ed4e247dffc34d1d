"""The navigation interface the agent drives, over the planning stack's :class:`Navigator`.

The agent needs only :class:`GoalNavigator`: set a goal, then call ``step`` once per control tick
with odometry and the current occupancy grid; each call returns a :class:`NavStep` with the
velocity to command and whether the goal is still being pursued, reached, or failed (a typed
outcome, never an exception). :class:`PlannedNavigator` adapts
:class:`finder.planning.navigator.Navigator` (a global planner + the dynamic-window controller +
recoveries) to it; :func:`make_planner` builds the global planner of a profile.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, Protocol

import numpy as np

from finder.errors import ConfigError
from finder.mapping.grid import OccupancyGrid
from finder.planning.astar import AStarPlanner
from finder.planning.fallback import FallbackPlanner
from finder.planning.navigator import ClearCallback, Navigator, NavigatorConfig, NavState
from finder.planning.ompl_planner import OmplConfig, OmplPlanner
from finder.planning.result import GlobalPlanner
from finder.types import STOP, OdometryReading, VelocityCommand

XY = tuple[float, float]
NavPhase = NavState  # the agent reads the planning stack's states as they are
PlannerName = Literal["ompl", "astar"]


@dataclass(frozen=True)
class NavStep:
    phase: NavPhase
    command: VelocityCommand
    reason: str = ""


class GoalNavigator(Protocol):
    def set_goal(self, goal_xy_m: XY) -> None: ...

    def clear_goal(self) -> None: ...

    def step(self, odom: OdometryReading, grid: OccupancyGrid, now_s: float) -> NavStep: ...


def make_planner(name: PlannerName, rng: np.random.Generator) -> GlobalPlanner:
    """``ompl``: RRT-Connect (best of 3) with A* when OMPL times out; ``astar``: grid A* (the paper's robot)."""
    if name == "ompl":
        return FallbackPlanner(OmplPlanner(OmplConfig(), rng), AStarPlanner())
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

    def set_goal(self, goal_xy_m: XY) -> None:
        self.navigator.set_goal(goal_xy_m, self._now_s)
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
