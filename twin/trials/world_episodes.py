"""The episode generator's Protocols over a planning costmap, and a factory for the seeded ``worlds`` houses.

Distances are 8-connected grid geodesics (``finder.planning.geodesic``) on the ground-truth map
inflated by the robot radius. An object instance usually stands on blocked cells, so its distance is
taken at the nearest traversable cell, if that lies within ``snap_radius_m`` (else unreachable).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from finder.agent_nav import TURTLEBOT2_INFLATION_M
from finder.planning.costmap import Costmap, CostmapConfig, build_costmap
from finder.planning.geodesic import geodesic_distance_field_m
from twin.trials.dataset import WorldRef
from twin.trials.episode_generator import EpisodeGenerator, EpisodeGeneratorConfig, SceneInstance
from twin.trials.errors import TrialsError

FloatArray = NDArray[np.float64]


class CostmapGeodesic:
    """``FreeSpace`` + ``DistanceOracle`` over a costmap's traversable (not blocked) cells."""

    def __init__(self, costmap: Costmap, snap_radius_m: float = 1.0) -> None:
        self.costmap = costmap
        self.free = ~costmap.blocked
        self._cells = np.argwhere(self.free)
        if self._cells.size == 0:
            raise TrialsError("the costmap has no traversable cell")
        distance, nearest = ndimage.distance_transform_edt(~self.free, return_indices=True)
        self._snap_distance_m = np.asarray(distance) * costmap.spec.resolution_m
        self._nearest = np.asarray(nearest)
        self.snap_radius_m = snap_radius_m

    def sample_free_xy(self, rng: np.random.Generator) -> tuple[float, float]:
        r, c = self._cells[int(rng.integers(len(self._cells)))]
        x, y = self.costmap.spec.cell_to_world(int(r), int(c))
        return float(x), float(y)

    def _snapped(self, points_xy: FloatArray) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.bool_]]:
        rows, cols = self.costmap.spec.world_to_cell(points_xy[:, 0], points_xy[:, 1])
        rows, cols = np.asarray(rows, dtype=np.int64), np.asarray(cols, dtype=np.int64)
        inside = np.asarray(self.costmap.spec.contains_cell(rows, cols))
        r = np.where(inside, rows, 0)
        c = np.where(inside, cols, 0)
        ok = inside & (self._snap_distance_m[r, c] <= self.snap_radius_m)
        return self._nearest[0][r, c], self._nearest[1][r, c], ok

    def distances_m(self, source_xy: tuple[float, float], points_xy: FloatArray) -> FloatArray:
        src_r, src_c, src_ok = self._snapped(np.asarray([source_xy], dtype=np.float64))
        points = np.asarray(points_xy, dtype=np.float64).reshape(-1, 2)
        if not src_ok[0]:
            return np.full(len(points), np.inf)
        field = geodesic_distance_field_m(self.costmap, (int(src_r[0]), int(src_c[0])))
        rows, cols, ok = self._snapped(points)
        return np.where(ok, field[rows, cols], np.inf)


@dataclass(frozen=True)
class HouseEpisodeConfig:
    robot_radius_m: float = TURTLEBOT2_INFLATION_M  # inflation of the ground-truth map, as the navigator's
    resolution_m: float = 0.05
    episodes: EpisodeGeneratorConfig = field(default_factory=EpisodeGeneratorConfig)


def house_episode_generator(seed: int, config: HouseEpisodeConfig | None = None) -> EpisodeGenerator:
    """Episode generator for ``worlds.generate_world(seed)`` on its inflated ground-truth grid."""
    from worlds.generator import generate_world
    from worlds.occupancy import ground_truth_grid

    config = config or HouseEpisodeConfig()
    world = generate_world(seed)
    grid = ground_truth_grid(world, config.resolution_m)
    geodesic = CostmapGeodesic(build_costmap(grid, CostmapConfig(inflation_radius_m=config.robot_radius_m)),
                               snap_radius_m=config.episodes.success_distance_m)
    instances = [SceneInstance(o.instance_id, o.category, o.pose.x_m, o.pose.y_m) for o in world.objects]
    ref = WorldRef(path=None, seed=seed, layout=world.metadata.layout)
    return EpisodeGenerator(ref, instances, geodesic, geodesic, config.episodes)
