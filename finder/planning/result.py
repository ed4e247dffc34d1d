"""Typed planning results and the interface every global planner implements.

A planning failure (blocked start, unreachable goal, timeout) is a value the caller handles,
never an exception. Only malformed input (NaN coordinates) raises :class:`PlanningInputError`.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Literal, Protocol

import numpy as np
from numpy.typing import NDArray

from finder.errors import FinderError
from finder.mapping.grid import OccupancyGrid
from finder.planning.costmap import Costmap
from finder.types import Pose2D

FloatArray = NDArray[np.float64]
XY = tuple[float, float]


class PlanningInputError(FinderError, ValueError):
    """A start or goal that is not a finite point (the message names which)."""


class PlanFailureReason(enum.Enum):
    START_OUTSIDE_MAP = "start_outside_map"
    START_BLOCKED = "start_blocked"
    GOAL_UNREACHABLE = "goal_unreachable"
    TIMEOUT = "timeout"
    NO_PATH = "no_path"


@dataclass(frozen=True)
class PlanSuccess:
    """A collision-free path: ``path_xy_m`` is (N, 2) world metres from (projected) start to goal."""

    path_xy_m: FloatArray
    length_m: float
    planning_time_s: float
    goal_xy_m: XY
    goal_projected: bool
    start_projected: bool
    planner: str
    ok: Literal[True] = True


@dataclass(frozen=True)
class PlanFailure:
    reason: PlanFailureReason
    message: str
    planning_time_s: float
    planner: str
    ok: Literal[False] = False


PlanResult = PlanSuccess | PlanFailure


class GlobalPlanner(Protocol):
    """Plans a path on an occupancy grid (inflated with the planner's costmap config) or a costmap."""

    @property
    def name(self) -> str: ...

    def plan(self, grid: OccupancyGrid | Costmap, start: Pose2D | XY, goal: XY) -> PlanResult: ...


def as_xy(point: Pose2D | XY | FloatArray, what: str) -> XY:
    """A finite (x, y) from a pose or a pair; raises :class:`PlanningInputError` naming ``what``."""
    if isinstance(point, Pose2D):
        x, y = point.x_m, point.y_m
    else:
        arr = np.asarray(point, dtype=np.float64).reshape(-1)
        if arr.shape != (2,):
            raise PlanningInputError(f"{what} must be an (x, y) pair, got shape {arr.shape}")
        x, y = float(arr[0]), float(arr[1])
    if not (math.isfinite(x) and math.isfinite(y)):
        raise PlanningInputError(f"{what} must be finite, got ({x}, {y})")
    return (x, y)


def polyline_length_m(path_xy_m: FloatArray) -> float:
    if len(path_xy_m) < 2:
        return 0.0
    return float(np.sum(np.hypot(*np.diff(path_xy_m, axis=0).T)))
