"""Finder+'s travel-aware frontier scores on hand-built maps, and the distance field they rest on."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from finder.agent.frontier_selection import FrontierSelector, UnifiedValueScorer
from finder.agent.travel import TravelAwareScorer, TravelConfig
from finder.mapping.frontiers import Frontier
from finder.mapping.grid import GridSpec
from finder.mapping.maps import FinderMaps, FinderMapsConfig
from finder.mapping.occupancy import OccupancyConfig
from finder.perception.text_embedders import HashingEmbedder
from finder.planning.astar import distance_field_cells
from finder.planning.costmap import CostmapConfig
from finder.planning.geodesic import geodesic_distance_field_m
from finder.types import Pose2D

SPEC = GridSpec.centered(12.0, 12.0, 0.1)
ROBOT = Pose2D(0.0, 0.0, 0.0)


@pytest.mark.slow
def test_the_distance_field_equals_an_independent_dijkstra() -> None:
    rng = np.random.default_rng(4)
    blocked = rng.random((40, 50)) < 0.3
    blocked[20, 25] = False
    ours = distance_field_cells(blocked, (20, 25))
    costmap = SimpleNamespace(blocked=blocked, spec=SimpleNamespace(resolution_m=1.0))
    reference = geodesic_distance_field_m(costmap, (20, 25))  # type: ignore[arg-type]
    free = ~blocked
    assert np.array_equal(np.isinf(ours[free]), np.isinf(reference[free]))
    finite = free & np.isfinite(reference)
    assert finite.sum() > 500 and np.allclose(ours[finite], reference[finite])


def _maps_with_wall() -> FinderMaps:
    """A seen, free 12 x 12 m map with a wall along x = 1 m from y = -6 to y = 4 m (passable above)."""
    config = FinderMapsConfig(occupancy=OccupancyConfig(robot_radius_m=9.0))
    maps = FinderMaps(SPEC, HashingEmbedder(), ("tv", "bed"), config)
    maps.occupancy.clear_footprint(ROBOT)  # marks the whole disc seen and free
    rows, cols = SPEC.world_to_cell(np.full(100, 1.0), np.linspace(-6.0, 4.0, 100))
    maps.occupancy.log_odds[rows, cols] = maps.occupancy.config.log_odds_max
    return maps


def _frontier(x_m: float, y_m: float, value: float) -> Frontier:
    r, c = SPEC.world_to_cell(x_m, y_m)
    cells = np.array([[int(r), int(c)]], dtype=np.int64)
    return Frontier(x_m, y_m, cells, value, math.hypot(x_m, y_m))


def test_a_frontier_behind_a_wall_is_as_far_as_the_way_round() -> None:
    scorer = TravelAwareScorer(_maps_with_wall(), CostmapConfig(inflation_radius_m=0.0), TravelConfig(coarse=1))
    behind, open_side = _frontier(2.0, 0.0, 1.0), _frontier(-3.0, 0.0, 1.0)
    d_behind, d_open = scorer.distances_m([behind, open_side], ROBOT)
    assert d_open == pytest.approx(3.0, abs=0.15)
    # Round the wall's end at (1, 4): up 4 m and across, then down 4 m: about 4.1 + 4.1 m.
    assert 8.0 <= d_behind <= 8.8
    assert scorer.maps.unified_max() == 4.0  # two targets, two channels each
    # U = V / 4 - 0.05 d; equal values: the open side wins, though the wall's side is nearer in a line.
    u_behind, u_open = scorer.score_all([behind, open_side], ROBOT)
    assert u_behind == pytest.approx(0.25 - 0.05 * d_behind) and u_open == pytest.approx(0.25 - 0.05 * d_open)
    assert FrontierSelector(scorer).select([behind, open_side], ROBOT).frontier is open_side  # type: ignore[union-attr]
    assert FrontierSelector(UnifiedValueScorer()).select([behind, open_side], ROBOT).frontier is behind  # type: ignore[union-attr]


def test_value_still_wins_when_it_pays_for_the_way() -> None:
    scorer = TravelAwareScorer(_maps_with_wall(), CostmapConfig(inflation_radius_m=0.0), TravelConfig(coarse=1))
    rich_far, poor_near = _frontier(-5.0, 0.0, 3.0), _frontier(-1.0, 0.0, 0.5)
    # 3/4 - 0.05 * 5 = 0.5 against 0.5/4 - 0.05 * 1 = 0.075
    assert scorer.score_all([rich_far, poor_near], ROBOT) == pytest.approx([0.5, 0.075], abs=0.01)


def test_inflation_closes_a_gap_narrower_than_the_robot() -> None:
    maps = _maps_with_wall()
    rows, cols = SPEC.world_to_cell(np.full(30, 1.0), np.linspace(4.0, 5.95, 30))
    maps.occupancy.log_odds[rows, cols] = maps.occupancy.config.log_odds_max  # the wall now reaches y = 6
    rows, cols = SPEC.world_to_cell(np.full(3, 1.0), np.array([-0.05, 0.0, 0.05]))
    maps.occupancy.log_odds[rows, cols] = maps.occupancy.config.log_odds_min  # a 0.2 m slot at y = 0
    behind = _frontier(2.0, 0.0, 1.0)
    thin = TravelAwareScorer(maps, CostmapConfig(inflation_radius_m=0.0), TravelConfig(coarse=1))
    assert thin.distances_m([behind], ROBOT)[0] == pytest.approx(2.0, abs=0.15)  # straight through the slot
    robot_sized = TravelAwareScorer(maps, CostmapConfig(inflation_radius_m=0.2), TravelConfig(coarse=1))
    assert robot_sized.distances_m([behind], ROBOT)[0] == pytest.approx(2.0 * 2.0)  # unreachable: 2 x straight
