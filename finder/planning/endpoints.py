"""Turning a requested start/goal into grid cells a planner can connect.

* A start inside the inflated zone escapes to the nearest free cell within ``start_escape_m``
  (the robot often stands closer to a wall than the inflation radius).
* A goal inside an obstacle (or its inflation, or off the map) is projected to the nearest free
  cell *reachable from the start* within ``goal_projection_m``; a free goal in another connected
  component is unreachable. Either way the caller learns it from a typed result.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from finder.planning.costmap import Costmap
from finder.planning.result import XY, PlanFailureReason

_EIGHT = np.ones((3, 3), dtype=bool)


@dataclass(frozen=True)
class Endpoints:
    start_rc: tuple[int, int]
    goal_rc: tuple[int, int]
    start_projected: bool
    goal_projected: bool


@dataclass(frozen=True)
class EndpointFailure:
    reason: PlanFailureReason
    message: str


def nearest_in_mask(costmap: Costmap, mask: np.ndarray, xy: XY, radius_m: float) -> tuple[int, int] | None:
    """The cell of ``mask`` whose centre is nearest to ``xy`` within ``radius_m`` (None if none)."""
    spec = costmap.spec
    window = spec.clipped_window(xy[0] - radius_m, xy[1] - radius_m, xy[0] + radius_m, xy[1] + radius_m)
    rows, cols = np.nonzero(mask[window])
    if len(rows) == 0:
        return None
    rows, cols = rows + window[0].start, cols + window[1].start
    x, y = spec.cell_to_world(rows, cols)
    d = np.hypot(x - xy[0], y - xy[1])
    best = int(np.argmin(d))
    if d[best] > radius_m:
        return None
    return int(rows[best]), int(cols[best])


def resolve_endpoints(
    costmap: Costmap, start: XY, goal: XY, start_escape_m: float, goal_projection_m: float
) -> Endpoints | EndpointFailure:
    spec = costmap.spec
    if not bool(spec.contains_world(start[0], start[1])):
        return EndpointFailure(PlanFailureReason.START_OUTSIDE_MAP, f"start {start} is outside the map")
    free = ~costmap.blocked
    sr, sc = (int(v) for v in spec.world_to_cell(start[0], start[1]))
    start_projected = False
    if not free[sr, sc]:
        cell = nearest_in_mask(costmap, free, start, start_escape_m)
        if cell is None:
            return EndpointFailure(
                PlanFailureReason.START_BLOCKED,
                f"start {start} is blocked with no free cell within {start_escape_m} m",
            )
        (sr, sc), start_projected = cell, True
    labels, _ = ndimage.label(free, structure=_EIGHT)
    component = labels == labels[sr, sc]
    gr, gc = (int(v) for v in spec.world_to_cell(goal[0], goal[1]))
    goal_inside = bool(spec.contains_cell(gr, gc))
    if goal_inside and free[gr, gc]:
        if not component[gr, gc]:
            return EndpointFailure(
                PlanFailureReason.GOAL_UNREACHABLE, f"goal {goal} is free but not connected to the start"
            )
        return Endpoints((sr, sc), (gr, gc), start_projected, False)
    cell = nearest_in_mask(costmap, component, goal, goal_projection_m)
    if cell is None:
        where = "blocked" if goal_inside else "outside the map"
        return EndpointFailure(
            PlanFailureReason.GOAL_UNREACHABLE,
            f"goal {goal} is {where} and no reachable free cell lies within {goal_projection_m} m",
        )
    return Endpoints((sr, sc), cell, start_projected, True)
