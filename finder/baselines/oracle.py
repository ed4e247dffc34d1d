"""The oracle upper bound: drive to ground-truth approach points in the optimal order.

The waypoints (label, (x, y)) come from the evaluator (``twin.evaluation.route.optimal_route``: the
optimal visiting order and instances on the ground-truth map); this agent only follows them with
the injected navigator and declares each label found when the navigator reports arrival. It
plans on a given grid (the ground-truth map) or, without one, on the occupancy map it builds
from its own depth frames. A waypoint the navigator fails ``max_failures`` times is skipped (the
label stays in ``remaining``); with no waypoint left the agent stops. On the ground-truth grid it plans
without its bumper marks: a contact there adds nothing the map does not already hold, and a mark left where
it grazed a door frame closed the one-cell channel the inflated map leaves through a narrow doorway, so
every retry within the mark's 30 s failed (test house 10005). Planning on its own maps, it keeps them.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from finder.agent.drive import DriveLoop
from finder.agent.navigation import BumperLayer, GoalNavigator, NavPhase, NavStep
from finder.agent.state import AgentConfig, AgentPhase, AgentStatus, FoundTarget, Goal
from finder.errors import ConfigError
from finder.mapping.frontiers import Frontier
from finder.mapping.grid import OccupancyGrid
from finder.mapping.maps import FinderMaps
from finder.robot import Robot
from finder.types import STOP, OdometryReading, StopReason

XY = tuple[float, float]
Waypoint = tuple[str, XY]


@dataclass(frozen=True)
class OracleConfig:
    max_failures: int = 3  # navigator failures on one waypoint before it is skipped

    def __post_init__(self) -> None:
        if self.max_failures < 1:
            raise ConfigError("OracleConfig.max_failures must be >= 1")


class OracleAgent:
    """AgentLike; see the module docstring. Exactly one of ``grid`` and ``maps`` is given."""

    def __init__(
        self,
        robot: Robot,
        navigator: GoalNavigator,
        waypoints: Sequence[Waypoint],
        agent_config: AgentConfig | None = None,
        grid: OccupancyGrid | None = None,
        maps: FinderMaps | None = None,
        config: OracleConfig | None = None,
    ) -> None:
        if (grid is None) == (maps is None):
            raise ConfigError("OracleAgent needs exactly one of a fixed grid and maps to build")
        self.robot = robot
        self.navigator = navigator
        self.waypoints = [(label, (float(xy[0]), float(xy[1]))) for label, xy in waypoints]
        self.agent_config = agent_config or AgentConfig()
        self.config = config or OracleConfig()
        self.grid = grid
        self.maps = maps
        self.found: list[FoundTarget] = []
        self.remaining: list[str] = list(dict.fromkeys(label for label, _ in self.waypoints))
        self.frontiers: list[Frontier] = []
        self._ticks = self.agent_config.ticks_per_decision(robot.control_period_s)
        self._index = 0
        self._failures = 0
        self._goal: Goal | None = None
        self._decisions = 0
        self._stop: StopReason | None = None
        self.driver = DriveLoop(robot, self.agent_config.drive)  # its marks are planned on only with own maps

    @property
    def goal(self) -> Goal | None:
        return self._goal

    @property
    def bumper_layer(self) -> BumperLayer:
        return self.driver.bumper_layer

    def step(self) -> AgentStatus:
        found_now: list[str] = []
        if self._stop is None:
            grid = self._current_grid()
            for _ in range(self._ticks):
                if self._goal is None and not self._next_goal():
                    break
                found_now.extend(self._tick(grid))
            if self._goal is None and self._index >= len(self.waypoints):
                self._finish()
        return self._status(tuple(found_now))

    def _current_grid(self) -> OccupancyGrid:
        if self.maps is None:
            assert self.grid is not None
            return self.grid
        pose = self.robot.odometry().pose
        frame = self.robot.capture()
        self.maps.update(frame, [], np.zeros(len(self.maps.targets), dtype=np.float32), footprint=pose)
        return self.bumper_layer.overlay(self.maps.occupancy_grid(), self.robot.now_s())

    def _next_goal(self) -> bool:
        if self._index >= len(self.waypoints):
            return False
        label, xy = self.waypoints[self._index]
        self._goal = Goal(AgentPhase.TO_TARGET, xy, label)
        self.navigator.set_goal(xy)
        return True

    def _tick(self, grid: OccupancyGrid) -> list[str]:
        assert self._goal is not None

        def nav_command(odom: OdometryReading, now_s: float) -> NavStep:
            return self.navigator.step(odom, grid, now_s)

        out = self.driver.tick(nav_command)
        found: list[str] = []
        if out.nav is None:
            return found
        if out.nav.phase is NavPhase.REACHED:
            label = self._goal.label
            if label in self.remaining:
                self.remaining.remove(label)
                self.found.append(FoundTarget(label, out.stamp_s, out.odom.pose))
                found.append(label)
            self._advance()
        elif out.nav.phase is NavPhase.FAILED:
            self._failures += 1
            if self._failures >= self.config.max_failures:
                self._advance()
            else:
                self.navigator.set_goal(self._goal.xy_m)
        return found

    def _advance(self) -> None:
        self._index += 1
        self._failures = 0
        self._goal = None
        self.navigator.clear_goal()

    def _finish(self) -> None:
        self.robot.command_velocity(STOP)
        self._stop = StopReason.NO_FRONTIER if self.remaining else StopReason.ALL_FOUND

    def _status(self, found_now: tuple[str, ...]) -> AgentStatus:
        self._decisions += 1
        phase = AgentPhase.DONE if self._stop is not None else AgentPhase.TO_TARGET
        return AgentStatus(self._decisions - 1, phase, self._goal, found_now, tuple(self.remaining), self._stop, 0)
