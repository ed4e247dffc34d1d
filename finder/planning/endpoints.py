"""Turning a requested start/goal into grid cells a planner can connect.

* A start inside the inflated zone escapes to the nearest free cell within ``start_escape_m``
  (the robot often stands closer to a wall than the inflation radius).
* A goal inside an obstacle (or its inflation, or off the map) is projected to the nearest free
  cell *reachable from the start* within ``goal_projection_m``; a free goal in another connected
  component is unreachable. Either way the caller learns it from a typed result.
* A goal only to be come near (``approach_point``): the seen, reachable free cell within a radius of
  it that is nearest to the start (the first of several radii that has one).
"""

from __future__ import annotations

from collections.abc import Sequence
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


def _start_cell(costmap: Costmap, start: XY, start_escape_m: float) -> tuple[tuple[int, int], bool] | EndpointFailure:
    """The start's cell, or the nearest free one within ``start_escape_m``; whether it was moved."""
    spec = costmap.spec
    if not bool(spec.contains_world(start[0], start[1])):
        return EndpointFailure(PlanFailureReason.START_OUTSIDE_MAP, f"start {start} is outside the map")
    sr, sc = (int(v) for v in spec.world_to_cell(start[0], start[1]))
    if not costmap.blocked[sr, sc]:
        return (sr, sc), False
    cell = nearest_in_mask(costmap, ~costmap.blocked, start, start_escape_m)
    if cell is None:
        return EndpointFailure(
            PlanFailureReason.START_BLOCKED,
            f"start {start} is blocked with no free cell within {start_escape_m} m",
        )
    return cell, True


def _component(costmap: Costmap, cell: tuple[int, int]) -> np.ndarray:
    """The free cells 8-connected to ``cell`` (a free cell)."""
    labels, _ = ndimage.label(~costmap.blocked, structure=_EIGHT)
    return np.asarray(labels == labels[cell])


def resolve_endpoints(
    costmap: Costmap, start: XY, goal: XY, start_escape_m: float, goal_projection_m: float
) -> Endpoints | EndpointFailure:
    spec = costmap.spec
    begin = _start_cell(costmap, start, start_escape_m)
    if isinstance(begin, EndpointFailure):
        return begin
    (sr, sc), start_projected = begin
    component = _component(costmap, (sr, sc))
    gr, gc = (int(v) for v in spec.world_to_cell(goal[0], goal[1]))
    goal_inside = bool(spec.contains_cell(gr, gc))
    if goal_inside and not costmap.blocked[gr, gc]:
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


def approach_point(costmap: Costmap, seen: np.ndarray, start: XY, goal: XY, radii_m: Sequence[float],
                   start_escape_m: float) -> XY | None:
    """For the first radius in ``radii_m`` that has any: the centre of the free, ``seen`` cell within it of
    ``goal``, connected to ``start`` through unblocked cells (seen or not, as the planners go), that lies
    nearest to the start; None if no radius has one. For a goal to come near rather than reach (a target
    object): its own cell is blocked or unseen, and the free cell nearest to *it* may lie behind the
    object or in space never seen, while the robot only has to stand within reach."""
    begin = _start_cell(costmap, start, start_escape_m)
    if isinstance(begin, EndpointFailure):
        return None
    component: np.ndarray | None = None
    for radius in radii_m:
        rows, cols = costmap.spec.disc_cells(goal[0], goal[1], radius)
        ok = seen[rows, cols] & ~costmap.blocked[rows, cols]
        if not ok.any():
            continue
        component = _component(costmap, begin[0]) if component is None else component
        keep = ok & component[rows, cols]
        rows, cols = rows[keep], cols[keep]
        if len(rows) == 0:
            continue
        x, y = costmap.spec.cell_to_world(rows, cols)
        best = int(np.argmin(np.hypot(x - start[0], y - start[1])))
        return float(x[best]), float(y[best])
    return None
