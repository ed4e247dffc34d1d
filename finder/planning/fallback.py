"""A planner that asks a second planner when the first one runs out of time or finds no path.

Typical use: OMPL RRT-Connect first (fast in open rooms), grid A* when a sampling planner
misses a narrow door within its budget. Failures that no planner can fix (blocked start,
unreachable goal) are returned at once.
"""

from __future__ import annotations

from dataclasses import replace

from finder.mapping.grid import OccupancyGrid
from finder.planning.costmap import Costmap
from finder.planning.result import XY, GlobalPlanner, PlanFailure, PlanFailureReason, PlanResult
from finder.types import Pose2D

_RETRYABLE = frozenset({PlanFailureReason.TIMEOUT, PlanFailureReason.NO_PATH})


class FallbackPlanner:
    def __init__(self, primary: GlobalPlanner, fallback: GlobalPlanner) -> None:
        self.primary = primary
        self.fallback = fallback

    @property
    def name(self) -> str:
        return f"{self.primary.name}+{self.fallback.name}"

    def plan(self, grid: OccupancyGrid | Costmap, start: Pose2D | XY, goal: XY) -> PlanResult:
        first = self.primary.plan(grid, start, goal)
        if not isinstance(first, PlanFailure) or first.reason not in _RETRYABLE:
            return first
        second = self.fallback.plan(grid, start, goal)
        return replace(second, planning_time_s=second.planning_time_s + first.planning_time_s)
