"""The episode sampler on hand-made maps: starts in the largest free area with clearance, reachable
instances only, target draws, point-goal bands."""

from __future__ import annotations

import numpy as np
import pytest

from finder.errors import ConfigError
from finder.mapping.grid import GridSpec, OccupancyGrid
from finder.planning.costmap import Costmap, CostmapConfig, build_costmap
from twin.evaluation.sampler import draw_point_goal, draw_start, draw_targets, reachable_instances
from worlds.model import ObjectPose, PlacedObject, World

SPEC = GridSpec.from_bounds(0.0, 0.0, 6.0, 3.0, 0.1)


def _costmap() -> Costmap:
    """A 4 x 3 m room (x < 4 m) and, behind a sealed wall at x = 4 m, a 2 x 3 m closet."""
    data = np.zeros(SPEC.shape, dtype=np.int8)
    data[0, :] = data[-1, :] = data[:, 0] = data[:, -1] = 100
    data[:, 40] = 100
    return build_costmap(OccupancyGrid(SPEC, data), CostmapConfig(inflation_radius_m=0.2))


def _obj(iid: str, category: str, x: float, y: float) -> PlacedObject:
    return PlacedObject(iid, category, "box", ObjectPose(x, y, 0.0), (0.4, 0.4, 0.5), "r0")


WORLD = World((), (), (), (_obj("tv0", "tv", 1.0, 1.5), _obj("bed0", "bed", 5.0, 1.5), _obj("sofa0", "sofa", 3.0, 1.0),
                           _obj("tv1", "tv", 5.2, 2.0)))


def test_starts_lie_in_the_largest_free_area_with_clearance() -> None:
    costmap = _costmap()
    for seed in range(20):
        start = draw_start(costmap, 0.5, np.random.default_rng(seed))
        assert start.x_m < 4.0  # the room, not the smaller closet
        r, c = costmap.spec.world_to_cell(start.x_m, start.y_m)
        assert float(costmap.clearance_m[int(r), int(c)]) >= 0.5
        assert -np.pi <= start.yaw_rad <= np.pi
    assert draw_start(costmap, 0.5, np.random.default_rng(3)) == draw_start(costmap, 0.5, np.random.default_rng(3))
    with pytest.raises(ConfigError, match="no free start cell"):
        draw_start(costmap, 5.0, np.random.default_rng(0))


def test_only_instances_reachable_from_the_start_count() -> None:
    costmap = _costmap()
    start = draw_start(costmap, 0.5, np.random.default_rng(0))
    reachable = reachable_instances(WORLD, costmap, start, 1.0)
    assert reachable == {"tv": (0,), "sofa": (2,)}  # the bed and the second TV are in the sealed closet


def test_targets_are_given_or_drawn_from_the_reachable_pool() -> None:
    reachable = {"tv": (0,), "sofa": (2,), "chair": (5,)}
    rng = np.random.default_rng(0)
    assert draw_targets(reachable, 2, ("sofa", "tv"), None, rng, "world 0") == ("sofa", "tv")
    with pytest.raises(ConfigError, match=r"\['bed'\] have no reachable instance in world 0"):
        draw_targets(reachable, 1, ("bed",), None, rng, "world 0")
    drawn = draw_targets(reachable, 2, None, ("tv", "sofa", "bed"), np.random.default_rng(1), "world 0")
    assert sorted(drawn) == ["sofa", "tv"]  # the pool's reachable categories, no chair
    with pytest.raises(ConfigError, match="only 2 reachable target categories"):
        draw_targets(reachable, 3, None, ("tv", "sofa", "bed"), rng, "world 0")


def test_point_goals_lie_in_the_distance_band() -> None:
    costmap = _costmap()
    start, goal, geodesic = draw_point_goal(costmap, np.random.default_rng(0), 2.0, 3.0) or pytest.fail("none")
    assert 2.0 <= geodesic <= 3.0 and goal[0] < 4.0 and start.x_m < 4.0
    assert draw_point_goal(costmap, np.random.default_rng(0), 40.0, 50.0) is None
