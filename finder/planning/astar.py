"""Grid A*: 8-connected, octile heuristic, optional clearance penalty, then corner-safe shortcutting.

The search (compiled with numba) runs on a flattened, blocked-padded copy of the costmap; diagonal
moves are allowed only when both side cells are free, so every cell-to-cell step is itself
supercover-free. Step cost = step length (cells) x (1 + penalty of the entered cell), penalty
= ``clearance_weight`` x max(0, 1 - (clearance - inflation) / ``clearance_band_m``).
"""

from __future__ import annotations

import heapq
import math
import time
from dataclasses import dataclass, field

import numba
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
    clearance_weight: float = 0.0  # 0 = pure shortest path
    clearance_band_m: float = 0.3
    shortcut: bool = True
    start_escape_m: float = 0.3
    goal_projection_m: float = 1.0

    def __post_init__(self) -> None:
        if not self.clearance_band_m > 0.0:
            raise ConfigError(f"AStarConfig.clearance_band_m must be positive, got {self.clearance_band_m}")
        for name in ("clearance_weight", "start_escape_m", "goal_projection_m"):
            if not getattr(self, name) >= 0.0:
                raise ConfigError(f"AStarConfig.{name} must be >= 0, got {getattr(self, name)}")


def _penalty(costmap: Costmap, config: AStarConfig) -> np.ndarray:
    excess = costmap.clearance_m - costmap.config.inflation_radius_m
    return config.clearance_weight * np.clip(1.0 - excess / config.clearance_band_m, 0.0, 1.0)


_MOVES = (0, 1, 2, 3, 4, 5, 6, 7)  # up, down, right, left, then the diagonals up-right, up-left, down-right, down-left
_DIAGONAL_SIDES = ((0, 2), (0, 3), (1, 2), (1, 3))  # the straight moves beside each diagonal


@numba.njit(cache=True)
def _search(
    free: np.ndarray, mult: np.ndarray, start: int, goal: int, wp: int
) -> tuple[np.ndarray, bool, np.ndarray]:
    """A* over the flat padded grid (row stride ``wp``): (parent of every cell, goal reached, g).

    ``goal`` -1 makes it Dijkstra (h = 0) over every cell reachable from ``start``: ``g`` is then
    the distance field in cells (inf where unreachable).

    Compiled: the same search in plain Python took ~80 ms per query on a 20 x 20 m house at 5 cm,
    and was the largest cost of a decision step after rendering. Ties in f go to the node nearer
    the goal (smaller h): in open or unknown space, where many nodes share an f, the search then
    runs down one of the equally short paths instead of widening over all of them."""
    g = np.full(free.size, np.inf)
    parent = np.full(free.size, -1, np.int64)
    closed = np.zeros(free.size, np.bool_)
    offsets = np.array([-wp, wp, 1, -1, 1 - wp, -1 - wp, 1 + wp, wp - 1])
    gr, gc = goal // wp, goal % wp
    g[start] = 0.0
    heap = [(0.0, 0.0, start)]
    while len(heap) > 0:
        node = heapq.heappop(heap)[2]
        if closed[node]:
            continue
        if node == goal:
            return parent, True, g
        closed[node] = True
        straight = (free[node - wp], free[node + wp], free[node + 1], free[node - 1])
        for move in _MOVES:
            nb = node + offsets[move]
            if not free[nb] or closed[nb]:
                continue
            if move >= 4:  # a diagonal step only between two free side cells: no corner is cut
                a, b = _DIAGONAL_SIDES[move - 4]
                if not (straight[a] and straight[b]):
                    continue
            cost = g[node] + (1.0 if move < 4 else _SQRT2) * mult[nb]
            if cost < g[nb]:
                g[nb] = cost
                parent[nb] = node
                h = 0.0
                if goal >= 0:
                    dr, dc = abs(nb // wp - gr), abs(nb % wp - gc)
                    h = dr + dc + (_SQRT2 - 2.0) * min(dr, dc)
                heapq.heappush(heap, (cost + h, h, nb))
    return parent, False, g


def astar_cells(
    blocked: np.ndarray, penalty: np.ndarray, start_rc: tuple[int, int], goal_rc: tuple[int, int]
) -> list[tuple[int, int]] | None:
    """Cell path start..goal, or None if no path exists."""
    _h, w = blocked.shape
    wp = w + 2
    free = np.pad(~blocked, 1, constant_values=False).ravel()
    mult = 1.0 + np.pad(penalty, 1, constant_values=0.0).ravel()
    start = (start_rc[0] + 1) * wp + start_rc[1] + 1
    goal = (goal_rc[0] + 1) * wp + goal_rc[1] + 1
    parent, found, _g = _search(free, mult, start, goal, wp)
    if not found:
        return None
    cells = []
    node = goal
    while node != -1:
        r, c = divmod(int(node), wp)
        cells.append((r - 1, c - 1))
        node = parent[node]
    return cells[::-1]


def distance_field_cells(blocked: np.ndarray, start_rc: tuple[int, int]) -> np.ndarray:
    """8-connected shortest distance (in cells, no corner cutting) from ``start_rc`` to every cell of
    ``blocked``'s grid; inf where unreachable or blocked. The A* search run without a goal."""
    h, w = blocked.shape
    wp = w + 2
    free = np.pad(~blocked, 1, constant_values=False).ravel()
    start = (start_rc[0] + 1) * wp + start_rc[1] + 1
    _parent, _found, g = _search(free, np.ones(free.size), start, -1, wp)
    return np.asarray(g.reshape(h + 2, wp)[1:-1, 1:-1])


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
        found = astar_cells(costmap.blocked, _penalty(costmap, self.config), ends.start_rc, ends.goal_rc)
        elapsed = time.perf_counter() - t0
        if found is None:
            return PlanFailure(PlanFailureReason.NO_PATH, "A* exhausted the free space", elapsed, self.name)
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
