"""Views of objects for judging a detector: the robot placed 1-4 m from an object, looking at it.

A view is drawn for one object (its category uniform over the asked categories the world holds,
then the instance uniform): a bearing ~ U[0, 2 pi) from the object's centre and the point on that
ray at a distance ``d`` ~ U[min, max] from its footprint, the robot's heading toward the object's
centre plus U[-jitter, jitter]. (Measured from the centre, a bed's 1 m put the camera against its side.) The robot's
position must be free in the episode's costmap (the robot can stand there) and the straight line
to the object must cross no occupied cell of the ground-truth grid outside the object's own
footprint (a clear line of sight at floor level). Up to ``max_tries`` draws per view; an object
that gets none is skipped. Every instance visible in the rendered frame is judged, not only the
one the view was drawn for.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from finder.errors import ConfigError
from finder.mapping.grid import OccupancyGrid
from finder.planning.costmap import Costmap
from finder.types import Pose2D
from twin.evaluation.found import footprint_distance_m
from worlds.model import PlacedObject, World


@dataclass(frozen=True)
class ViewSamplerConfig:
    min_distance_m: float = 1.0
    max_distance_m: float = 4.0
    heading_jitter_rad: float = math.radians(10.0)
    max_tries: int = 60
    footprint_margin_m: float = 0.05  # cells this close to the object's footprint (and within 1.5 cells) are its own

    def __post_init__(self) -> None:
        if not 0.0 < self.min_distance_m <= self.max_distance_m:
            raise ConfigError("ViewSamplerConfig: need 0 < min_distance_m <= max_distance_m")
        if self.max_tries < 1:
            raise ConfigError("ViewSamplerConfig.max_tries must be >= 1")


@dataclass(frozen=True)
class View:
    pose: Pose2D
    object_index: int  # in world.objects: the object the view was drawn for
    distance_m: float  # from the object's footprint


def point_at_distance(obj: PlacedObject, bearing_rad: float, distance_m: float) -> tuple[float, float]:
    """The point on the ray from the object's centre along ``bearing_rad`` whose distance to the footprint
    is ``distance_m`` (the distance grows monotonically along the ray: bisection)."""
    c, s = math.cos(bearing_rad), math.sin(bearing_rad)
    lo, hi = 0.0, distance_m + math.hypot(obj.size_m[0], obj.size_m[1])
    for _ in range(40):
        mid = (lo + hi) / 2.0
        if float(footprint_distance_m(obj, obj.pose.x_m + mid * c, obj.pose.y_m + mid * s)) < distance_m:
            lo = mid
        else:
            hi = mid
    return obj.pose.x_m + hi * c, obj.pose.y_m + hi * s


def line_of_sight(truth: OccupancyGrid, obj: PlacedObject, x_m: float, y_m: float, margin_m: float) -> bool:
    """True when the segment from (x, y) to the object's centre crosses no occupied cell but the object's."""
    spec = truth.spec
    length = math.hypot(obj.pose.x_m - x_m, obj.pose.y_m - y_m)
    n = max(2, math.ceil(length / (spec.resolution_m / 2.0)) + 1)
    xs = np.linspace(x_m, obj.pose.x_m, n)
    ys = np.linspace(y_m, obj.pose.y_m, n)
    outside = footprint_distance_m(obj, xs, ys) > max(margin_m, 1.5 * spec.resolution_m)  # its rasterised cells
    rows, cols = spec.world_to_cell(xs[outside], ys[outside])
    inside = (rows >= 0) & (rows < spec.height_cells) & (cols >= 0) & (cols < spec.width_cells)
    if not inside.all():
        return False
    return not bool(truth.occupied()[rows, cols].any())


def _free(costmap: Costmap, x_m: float, y_m: float) -> bool:
    row, col = costmap.spec.world_to_cell(x_m, y_m)
    if not (0 <= row < costmap.spec.height_cells and 0 <= col < costmap.spec.width_cells):
        return False
    return not bool(costmap.blocked_at_cells(row, col))


def draw_view(world: World, truth: OccupancyGrid, costmap: Costmap, index: int, rng: np.random.Generator,
              config: ViewSamplerConfig) -> View | None:
    obj = world.objects[index]
    for _ in range(config.max_tries):
        d = float(rng.uniform(config.min_distance_m, config.max_distance_m))
        bearing = float(rng.uniform(0.0, 2.0 * math.pi))
        x, y = point_at_distance(obj, bearing, d)
        if not _free(costmap, x, y) or not line_of_sight(truth, obj, x, y, config.footprint_margin_m):
            continue
        heading = bearing + math.pi + float(rng.uniform(-config.heading_jitter_rad, config.heading_jitter_rad))
        return View(Pose2D(x, y, math.atan2(math.sin(heading), math.cos(heading))), index, d)
    return None


def draw_views(world: World, truth: OccupancyGrid, costmap: Costmap, categories: Sequence[str], n_views: int,
               rng: np.random.Generator, config: ViewSamplerConfig | None = None) -> Iterator[View]:
    """Up to ``n_views`` views of objects of ``categories`` (see the module docstring)."""
    cfg = config or ViewSamplerConfig()
    by_category: dict[str, list[int]] = {}
    for i, obj in enumerate(world.objects):
        if obj.category in categories:
            by_category.setdefault(obj.category, []).append(i)
    names = sorted(by_category)
    if not names:
        return
    for _ in range(n_views):
        indices = by_category[names[int(rng.integers(len(names)))]]
        view = draw_view(world, truth, costmap, indices[int(rng.integers(len(indices)))], rng, cfg)
        if view is not None:
            yield view
