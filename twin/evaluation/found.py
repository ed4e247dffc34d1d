"""The found judge: distance to an instance's footprint, goal regions, and whether a target was found.

A target counts as found when the TRUE robot pose lies within the success distance (Habitat
ObjectNav: 1.0 m) of the footprint of one of its reachable instances. In an episode the judge rules
on each target the method declares found, at the pose where it declared it; the Gymnasium env,
which has no "found" action, asks at every step and also requires the instance to be in view.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from finder.planning.costmap import Costmap
from finder.types import Pose2D
from worlds.model import PlacedObject, World

BoolArray = NDArray[np.bool_]


def footprint_distance_m(obj: PlacedObject, x_m: float | NDArray[np.float64], y_m: float | NDArray[np.float64]
                         ) -> NDArray[np.float64]:
    """Distance from points to the object's oriented footprint rectangle (0 inside)."""
    c, s = math.cos(obj.pose.yaw_rad), math.sin(obj.pose.yaw_rad)
    dx = np.asarray(x_m, dtype=np.float64) - obj.pose.x_m
    dy = np.asarray(y_m, dtype=np.float64) - obj.pose.y_m
    lx, ly = c * dx + s * dy, -s * dx + c * dy
    ex = np.maximum(np.abs(lx) - obj.size_m[0] / 2.0, 0.0)
    ey = np.maximum(np.abs(ly) - obj.size_m[1] / 2.0, 0.0)
    return np.asarray(np.hypot(ex, ey))


def goal_region(costmap: Costmap, obj: PlacedObject, success_distance_m: float) -> BoolArray:
    """Traversable cells whose centre lies within the success distance of the object's footprint."""
    rows, cols = np.mgrid[0 : costmap.spec.height_cells, 0 : costmap.spec.width_cells]
    x, y = costmap.spec.cell_to_world(rows, cols)
    return np.asarray((footprint_distance_m(obj, x, y) <= success_distance_m) & ~costmap.blocked)


@dataclass(frozen=True)
class FoundJudge:
    """The evaluator's found rule (see the module docstring) over a world's reachable instances."""

    world: World
    reachable: Mapping[str, tuple[int, ...]]  # category -> indices in world.objects with a reachable goal region
    success_distance_m: float

    def is_found(self, label: str, pose: Pose2D, visible: Collection[str] | None = None) -> bool:
        """Whether ``label`` is found at the true ``pose``; with ``visible`` (instance ids in view), only
        instances in view count."""
        for i in self.reachable.get(label, ()):
            obj = self.world.objects[i]
            if visible is not None and obj.instance_id not in visible:
                continue
            if float(footprint_distance_m(obj, pose.x_m, pose.y_m)) <= self.success_distance_m:
                return True
        return False
