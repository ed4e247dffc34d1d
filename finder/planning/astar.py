"""Grid A*: 8-connected, octile heuristic, optional clearance penalty, then corner-safe shortcutting.

The search runs on a flattened, blocked-padded copy of the costmap with ``heapq``; diagonal
moves are allowed only when both side cells are free, so every cell-to-cell step is itself
supercover-free. Step cost = step length (cells) x (1 + penalty of the entered cell), penalty
= ``clearance_weight`` x max(0, 1 - (clearance - inflation) / ``clearance_band_m``).
"""

from __future__ import annotations

import heapq
import math
import time
from dataclasses import dataclass, field

import numpy as np

from finder.errors import ConfigError
from finder.mapping.grid import OccupancyGrid
from finder.planning.costmap import Costmap, CostmapConfig, as_costmap
from finder.planning.endpoints import EndpointFailure, resolve_endpoints
from finder.planning.lines import shortcut_path
from finder.planning.result import (
    XY,
    PlanFailure,
    PlanFailureReason,
    PlanResult,
    PlanSuccess,
    as_xy,
    polyline_length_m,
)
from finder.types import Pose2D

_SQRT2 = math.sqrt(2.0)


@dataclass(frozen=True)
class AStarConfig:
    costmap: CostmapConfig = field(default_factory=CostmapConfig)
    timeout_s: float = 2.0
    clearance_weight: float = 0.0  # 0 = pure shortest path
    clearance_band_m: float = 0.3
    shortcut: bool = True
    start_escape_m: float = 0.3
    goal_projection_m: float = 1.0

    def __post_init__(self) -> None:
        for name in ("timeout_s", "clearance_band_m"):
            if not getattr(self, name) > 0.0:
                raise ConfigError(f"AStarConfig.{name} must be positive, got {getattr(self, name)}")
        for name in ("clearance_weight", "start_escape_m", "goal_projection_m"):
            if not getattr(self, name) >= 0.0:
                raise ConfigError(f"AStarConfig.{name} must be >= 0, got {getattr(self, name)}")


def _penalty(costmap: Costmap, config: AStarConfig) -> np.ndarray:
    excess = costmap.clearance_m - costmap.config.inflation_radius_m
    return config.clearance_weight * np.clip(1.0 - excess / config.clearance_band_m, 0.0, 1.0)


def astar_cells(
    blocked: np.ndarray,
    penalty: np.ndarray,
    start_rc: tuple[int, int],
    goal_rc: tuple[int, int],
    deadline_s: float,
) -> list[tuple[int, int]] | float | None:
    """Cell path start..goal, None if no path exists, or the elapsed-time float on timeout.

    Ties in f go to the node nearer the goal (smaller h): in open or unknown space, where many
    nodes share an f, the search then runs down one of the equally short paths instead of
    widening over all of them."""
    _h, w = blocked.shape
    wp = w + 2
    free = np.pad(~blocked, 1, constant_values=False).ravel().tolist()
    mult = (1.0 + np.pad(penalty, 1, constant_values=0.0)).ravel().tolist()
    start = (start_rc[0] + 1) * wp + start_rc[1] + 1
    goal = (goal_rc[0] + 1) * wp + goal_rc[1] + 1
    gr, gc = divmod(goal, wp)
    g: dict[int, float] = {start: 0.0}
    parent: dict[int, int] = {start: -1}
    closed: set[int] = set()
    heap: list[tuple[float, float, int]] = [(0.0, 0.0, start)]
    pop, push = heapq.heappop, heapq.heappush
    expansions = 0
    while heap:
        node = pop(heap)[2]
        if node in closed:
            continue
        if node == goal:
            return _unwind(parent, goal, wp)
        closed.add(node)
        expansions += 1
        if expansions % 2048 == 0 and time.perf_counter() > deadline_s:
            return float(expansions)
        base = g[node]
        up, down, right, left = node - wp, node + wp, node + 1, node - 1
        f_up, f_down, f_right, f_left = free[up], free[down], free[right], free[left]
        moves = [(nb, 1.0) for nb, ok in ((up, f_up), (down, f_down), (right, f_right), (left, f_left)) if ok]
        # a diagonal step only between two free side cells: no corner is cut
        if f_up and f_right and free[up + 1]:
            moves.append((up + 1, _SQRT2))
        if f_up and f_left and free[up - 1]:
            moves.append((up - 1, _SQRT2))
        if f_down and f_right and free[down + 1]:
            moves.append((down + 1, _SQRT2))
        if f_down and f_left and free[down - 1]:
            moves.append((down - 1, _SQRT2))
        for nb, step in moves:
            if nb in closed:
                continue
            cost = base + step * mult[nb]
            if cost < g.get(nb, math.inf):
                g[nb] = cost
                parent[nb] = node
                r, c = divmod(nb, wp)
                dr, dc = abs(r - gr), abs(c - gc)
                heur = (dr + dc) + (_SQRT2 - 2.0) * (dr if dr < dc else dc)
                push(heap, (cost + heur, heur, nb))
    return None


def _unwind(parent: dict[int, int], goal: int, wp: int) -> list[tuple[int, int]]:
    cells = []
    node = goal
    while node != -1:
        r, c = divmod(node, wp)
        cells.append((r - 1, c - 1))
        node = parent[node]
    return cells[::-1]


class AStarPlanner:
    """:class:`GlobalPlanner` on the grid; deterministic."""

    def __init__(self, config: AStarConfig | None = None) -> None:
        self.config = config or AStarConfig()

    @property
    def name(self) -> str:
        return "astar"

    def plan(self, grid: OccupancyGrid | Costmap, start: Pose2D | XY, goal: XY) -> PlanResult:
        t0 = time.perf_counter()
        start_xy, goal_xy = as_xy(start, "start"), as_xy(goal, "goal")
        costmap = as_costmap(grid, self.config.costmap)
        ends = resolve_endpoints(costmap, start_xy, goal_xy, self.config.start_escape_m, self.config.goal_projection_m)
        if isinstance(ends, EndpointFailure):
            return PlanFailure(ends.reason, ends.message, time.perf_counter() - t0, self.name)
        found = astar_cells(
            costmap.blocked,
            _penalty(costmap, self.config),
            ends.start_rc,
            ends.goal_rc,
            t0 + self.config.timeout_s,
        )
        elapsed = time.perf_counter() - t0
        if found is None:
            return PlanFailure(PlanFailureReason.NO_PATH, "A* exhausted the free space", elapsed, self.name)
        if isinstance(found, float):
            msg = f"A* ran out of its {self.config.timeout_s} s budget"
            return PlanFailure(PlanFailureReason.TIMEOUT, msg, elapsed, self.name)
        rows, cols = np.array(found).T
        x, y = costmap.spec.cell_to_world(rows, cols)
        path = np.stack((x, y), axis=1)
        if not ends.start_projected:
            path[0] = start_xy  # same free cell as its centre
        if not ends.goal_projected:
            path[-1] = goal_xy
        if self.config.shortcut:
            path = shortcut_path(costmap, path)
        return PlanSuccess(
            path_xy_m=path,
            length_m=polyline_length_m(path),
            planning_time_s=time.perf_counter() - t0,
            goal_xy_m=(float(path[-1, 0]), float(path[-1, 1])),
            goal_projected=ends.goal_projected,
            start_projected=ends.start_projected,
            planner=self.name,
        )
