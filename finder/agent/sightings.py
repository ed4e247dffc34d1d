"""Far sightings (beyond the paper, opt-in): a target seen beyond the depth range points the way.

The Kinect measures depth to 4 m, but its image shows a sofa at the end of a 7 m hall. Finder's maps
and waypoints need depth, so that detection changes nothing and the search may head elsewhere. Here
a target detected with no waypoint (no valid depth on its mask) and a clear view along its bearing is
a *sighting*: the ray from the camera through the mask's median column, on the floor plane, clear of
the map's obstacles for at least ``min_clear_m`` (else the detection is not far). "No waypoint" also
covers a mask with too little valid depth, a sliver or a target nearer than the depth range; the clear
ray is what keeps most of those out.
It is followed to the frontier nearest the ray (within ``max_offset_m`` of it, ahead of the camera):
a goal on the edge of the known map, which the planner can reach, rather than a point in unseen
space. From there the target is nearer, and once it is within the depth range an ordinary waypoint takes
over.

A sighting is followed only while no confirmed track of any remaining target exists (those are
located, sightings are not), for at most ``memory_s`` after it was last seen; a goal reached or given
up is not followed again (``reject_radius_m``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from finder.errors import ConfigError
from finder.mapping.frontiers import Frontier
from finder.mapping.grid import OccupancyGrid
from finder.types import Detection, RgbdFrame

XY = tuple[float, float]


@dataclass(frozen=True)
class SightingConfig:
    follow: bool = False  # opt-in (method.agent.sightings.follow); no shipped method follows them
    min_clear_m: float = 1.5  # the ray must be clear of the map's obstacles this far
    min_mask_px: int = 12  # a smaller mask gives no reliable bearing
    memory_s: float = 10.0  # a sighting not renewed for this long is forgotten
    reject_radius_m: float = 1.0  # a goal this close to one reached or given up is not followed
    max_offset_m: float = 1.0  # a frontier this far from the ray at most is on the way

    def __post_init__(self) -> None:
        if min(self.min_clear_m, self.reject_radius_m, self.max_offset_m) < 0.0:
            raise ConfigError("SightingConfig needs min_clear_m, reject_radius_m, max_offset_m >= 0")
        if not self.memory_s > 0.0:
            raise ConfigError("SightingConfig.memory_s must be positive")
        if self.min_mask_px < 1:
            raise ConfigError("SightingConfig.min_mask_px must be >= 1")


@dataclass(frozen=True)
class Sighting:
    label: str
    origin_xy_m: XY  # the camera's position
    bearing_rad: float  # world yaw of the ray
    stamp_s: float


def bearing_rad(frame: RgbdFrame, mask: np.ndarray) -> float:
    """World yaw of the ray through the mask's median pixel column, on the floor plane."""
    cols = np.nonzero(mask)[1]
    u = float(np.median(cols))
    ray_optical = frame.intrinsics.backproject(u, frame.intrinsics.cy_px, 1.0)  # on the optical axis' row
    ray_world = np.asarray(frame.T_world_camera, dtype=np.float64)[:3, :3] @ ray_optical
    return math.atan2(float(ray_world[1]), float(ray_world[0]))


def far_sighting(frame: RgbdFrame, detection: Detection, grid: OccupancyGrid,
                 config: SightingConfig) -> Sighting | None:
    """The sighting of a detection that made no waypoint, or ``None`` when its mask is too small or an
    obstacle of the map lies on the ray within ``min_clear_m``."""
    mask = detection.mask
    if int(np.count_nonzero(mask)) < config.min_mask_px:
        return None
    yaw = bearing_rad(frame, mask)
    origin = np.asarray(frame.T_world_camera, dtype=np.float64)[:2, 3]
    xy = (float(origin[0]), float(origin[1]))
    if first_obstacle_m(grid, xy, yaw, frame.max_range_m) < config.min_clear_m:
        return None
    return Sighting(detection.label, xy, yaw, frame.stamp_s)


def frontier_along(sighting: Sighting, frontiers: Sequence[Frontier], max_offset_m: float) -> Frontier | None:
    """The frontier whose midpoint lies nearest the sighting's ray, ahead of its origin and within
    ``max_offset_m`` of it (ties: the nearer along the ray)."""
    ux, uy = math.cos(sighting.bearing_rad), math.sin(sighting.bearing_rad)
    best: tuple[float, float, Frontier] | None = None
    for f in frontiers:
        dx, dy = f.x_m - sighting.origin_xy_m[0], f.y_m - sighting.origin_xy_m[1]
        along, offset = dx * ux + dy * uy, abs(dy * ux - dx * uy)
        if along > 0.0 and offset <= max_offset_m and (best is None or (offset, along) < best[:2]):
            best = (offset, along, f)
    return None if best is None else best[2]


def first_obstacle_m(grid: OccupancyGrid, origin: XY, yaw_rad: float, max_m: float) -> float:
    """Distance along the ray to the first occupied cell (or the map's edge), at most ``max_m``."""
    spec = grid.spec
    step = spec.resolution_m / 2.0
    distances = np.arange(step, max_m + 1e-9, step)
    x = origin[0] + distances * math.cos(yaw_rad)
    y = origin[1] + distances * math.sin(yaw_rad)
    rows, cols = spec.world_to_cell(x, y)
    inside = spec.contains_cell(rows, cols)
    blocked = ~inside
    blocked[inside] = grid.occupied()[rows[inside], cols[inside]]
    hits = np.nonzero(blocked)[0]
    return float(distances[hits[0]] - step) if len(hits) else float(max_m)


class SightingMemory:
    """The latest sighting of each target, its expiry, and the goals given up."""

    def __init__(self, config: SightingConfig) -> None:
        self.config = config
        self._latest: dict[str, Sighting] = {}
        self._rejected: list[XY] = []

    def observe(self, sighting: Sighting) -> None:
        self._latest[sighting.label] = sighting

    def forget(self, label: str) -> None:
        self._latest.pop(label, None)

    def reject(self, goal_xy_m: XY) -> None:
        """A sighting's goal reached or given up: no frontier near it is followed for a sighting again."""
        self._rejected.append(goal_xy_m)

    def goal(self, labels: Sequence[str], frontiers: Sequence[Frontier], now_s: float) -> tuple[str, Frontier] | None:
        """The label and frontier to follow: the freshest live sighting of ``labels`` with a frontier on
        its way that was not given up."""
        live = sorted((s for label in labels if (s := self._latest.get(label)) is not None
                       and now_s - s.stamp_s <= self.config.memory_s), key=lambda s: (-s.stamp_s, s.label))
        open_frontiers = [f for f in frontiers if not self._is_rejected((f.x_m, f.y_m))]
        for sighting in live:
            frontier = frontier_along(sighting, open_frontiers, self.config.max_offset_m)
            if frontier is not None:
                return sighting.label, frontier
        return None

    def _is_rejected(self, xy: XY) -> bool:
        return any(math.dist(xy, r) <= self.config.reject_radius_m for r in self._rejected)
