"""Finder+ (beyond the paper): frontier value traded against the travel it costs.

The paper's rule heads for the highest-scoring frontier wherever it is. Finder+ scores a frontier
by its unified value (Eq. 6) as a share of the most the unified map can hold (the sum of the fused
channels' weights, so the scale does not change as targets are found) minus ``cost_per_m`` for
every metre the robot must drive to reach it:

    U(f) = V(f) / V_max  -  cost_per_m * d(f)

``d`` is the geodesic distance through the agent's own map (obstacles inflated by the robot's
radius, unseen space passable as the planner treats it), from a Dijkstra field computed once per
selection at ``coarse`` times the map's cell size; a frontier the field cannot reach costs its
straight-line distance times ``unreachable_factor``. A frontier in the next room behind a wall is
then as far as the door makes it, and a slightly better frontier across the house no longer pulls
the robot away from the one beside it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np

from finder.errors import ConfigError
from finder.mapping.frontiers import Frontier
from finder.mapping.maps import FinderMaps
from finder.mapping.visibility import Window
from finder.planning.astar import distance_field_cells
from finder.planning.costmap import CostmapConfig
from finder.types import Pose2D


@dataclass(frozen=True)
class TravelConfig:
    cost_per_m: float = 0.05  # share of the unified map's full scale given up per metre of travel
    coarse: int = 2  # the distance field's cell = this many map cells (0.1 m at 5 cm)
    unreachable_factor: float = 2.0

    def __post_init__(self) -> None:
        if self.cost_per_m < 0.0 or self.coarse < 1 or self.unreachable_factor < 1.0:
            raise ConfigError("TravelConfig needs cost_per_m >= 0, coarse >= 1 and unreachable_factor >= 1")


class TravelAwareScorer:
    """A set scorer (:class:`finder.agent.frontier_selection.SetFrontierScorer`): one distance field
    serves every frontier of a selection."""

    def __init__(self, maps: FinderMaps, costmap: CostmapConfig, config: TravelConfig | None = None) -> None:
        self.maps = maps
        self.costmap = costmap
        self.config = config or TravelConfig()

    @property
    def name(self) -> str:
        return "travel"

    def score(self, frontier: Frontier, robot: Pose2D) -> float:
        return self.score_all([frontier], robot)[0]

    def score_all(self, frontiers: Sequence[Frontier], robot: Pose2D) -> list[float]:
        if not frontiers:
            return []
        scale = self.maps.unified_max() or 1.0
        distances = self.distances_m(frontiers, robot)
        return [float(f.value) / scale - self.config.cost_per_m * d for f, d in zip(frontiers, distances, strict=True)]

    def distances_m(self, frontiers: Sequence[Frontier], robot: Pose2D) -> list[float]:
        """Geodesic distance from the robot to the nearest cell of each frontier, through the explored
        window (every frontier lies inside it; the robot too)."""
        k = self.config.coarse
        occupancy = self.maps.occupancy
        win = occupancy.explored_window()
        r, c = self.maps.spec.world_to_cell(robot.x_m, robot.y_m)
        if win is None:
            return [self._fallback_m(f, robot) for f in frontiers]
        blocked = self._coarse_blocked(win, k)
        start = (int(r) - win.row0) // k, (int(c) - win.col0) // k
        if not (0 <= start[0] < blocked.shape[0] and 0 <= start[1] < blocked.shape[1]):
            return [self._fallback_m(f, robot) for f in frontiers]
        blocked[max(start[0] - 2, 0) : start[0] + 3, max(start[1] - 2, 0) : start[1] + 3] = False  # its own spot
        field = distance_field_cells(blocked, start) * (self.maps.spec.resolution_m * k)
        out = []
        for f in frontiers:
            rows = np.clip((f.cells_rc[:, 0] - win.row0) // k, 0, field.shape[0] - 1)
            cols = np.clip((f.cells_rc[:, 1] - win.col0) // k, 0, field.shape[1] - 1)
            d = float(field[rows, cols].min())
            out.append(d if math.isfinite(d) else self._fallback_m(f, robot))
        return out

    def _fallback_m(self, frontier: Frontier, robot: Pose2D) -> float:
        return self.config.unreachable_factor * math.hypot(frontier.x_m - robot.x_m, frontier.y_m - robot.y_m)

    def _coarse_blocked(self, win: Window, k: int) -> np.ndarray:
        """The window's occupied cells (as ``OccupancyGrid.occupied`` reads them) pooled to ``k`` x ``k``
        blocks (any occupied), grown by the inflation radius."""
        occupancy = self.maps.occupancy
        rows, cols = slice(win.row0, win.row0 + win.rows), slice(win.col0, win.col0 + win.cols)
        percent = np.rint(100.0 / (1.0 + np.exp(-occupancy.log_odds[rows, cols])))
        occupied = occupancy.observed[rows, cols] & (percent >= self.costmap.occupied_threshold)
        h, w = occupied.shape
        pad = np.zeros((-(-h // k) * k, -(-w // k) * k), dtype=bool)
        pad[:h, :w] = occupied
        pooled = pad.reshape(pad.shape[0] // k, k, pad.shape[1] // k, k).any(axis=(1, 3))
        radius = self.costmap.inflation_radius_m / (self.maps.spec.resolution_m * k)
        if radius <= 0.0:
            return np.asarray(pooled)
        free_distance = cv2.distanceTransform(np.asarray(~pooled, dtype=np.uint8), cv2.DIST_L2, 5)
        return np.asarray(free_distance <= radius)
