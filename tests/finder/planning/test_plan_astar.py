"""Grid A* planner and grid geodesic distance: hand-computed cases and random houses."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from finder.mapping.grid import OCCUPIED, GridSpec, OccupancyGrid
from finder.planning.astar import AStarConfig, AStarPlanner
from finder.planning.costmap import CostmapConfig, build_costmap
from finder.planning.geodesic import geodesic_distance_field_m
from finder.planning.result import PlanFailure, PlanFailureReason, PlanningInputError, PlanSuccess
from finder.types import Pose2D

from .synthetic_houses import make_house, random_free_point, segment_touches_blocked

NO_INFLATION = CostmapConfig(inflation_radius_m=0.0)


def _cell(spec: GridSpec, xy: tuple[float, float]) -> tuple[int, int]:
    r, c = spec.world_to_cell(*xy)
    return int(r), int(c)


def _empty(h: int = 10, w: int = 10) -> OccupancyGrid:
    return OccupancyGrid(GridSpec(0.0, 0.0, 1.0, h, w), np.zeros((h, w), dtype=np.int8))


def test_raw_astar_length_is_the_octile_distance() -> None:
    planner = AStarPlanner(AStarConfig(costmap=NO_INFLATION, shortcut=False))
    result = planner.plan(_empty(), (0.5, 0.5), (5.5, 3.5))  # 3 diagonal + 2 straight steps
    assert isinstance(result, PlanSuccess)
    assert result.length_m == pytest.approx(3 * math.sqrt(2.0) + 2.0)
    assert len(result.path_xy_m) == 6


def test_shortcut_astar_in_open_space_is_the_straight_line() -> None:
    result = AStarPlanner(AStarConfig(costmap=NO_INFLATION)).plan(_empty(), Pose2D(0.2, 0.3, 1.0), (9.7, 6.1))
    assert isinstance(result, PlanSuccess)
    np.testing.assert_allclose(result.path_xy_m, [[0.2, 0.3], [9.7, 6.1]])
    assert result.length_m == pytest.approx(math.hypot(9.5, 5.8))
    assert not result.goal_projected and result.planner == "astar"


def test_wall_with_door_forces_the_path_through_the_door() -> None:
    data = np.zeros((10, 10), dtype=np.int8)
    data[:, 5] = OCCUPIED
    data[8, 5] = 0  # the door: row 8
    grid = OccupancyGrid(GridSpec(0.0, 0.0, 1.0, 10, 10), data)
    result = AStarPlanner(AStarConfig(costmap=NO_INFLATION)).plan(grid, (0.5, 0.5), (9.5, 0.5))
    assert isinstance(result, PlanSuccess)
    # Straight lines to the door cell's corners and back: pass through row 8 only at column 5.
    door_rows = {int(y) for x, y in result.path_xy_m if 5.0 <= x < 6.0}
    assert door_rows <= {8}
    assert result.length_m > 2 * math.hypot(4.5, 7.5)


def test_unreachable_goal_is_a_typed_failure() -> None:
    data = np.zeros((10, 10), dtype=np.int8)
    data[:, 5] = OCCUPIED
    grid = OccupancyGrid(GridSpec(0.0, 0.0, 1.0, 10, 10), data)
    result = AStarPlanner(AStarConfig(costmap=NO_INFLATION)).plan(grid, (0.5, 0.5), (9.5, 0.5))
    assert isinstance(result, PlanFailure) and result.reason is PlanFailureReason.GOAL_UNREACHABLE
    assert not result.ok and "not connected" in result.message


def test_nan_start_raises_an_input_error_naming_it() -> None:
    with pytest.raises(PlanningInputError, match="start"):
        AStarPlanner().plan(_empty(), (math.nan, 0.0), (1.0, 1.0))
    with pytest.raises(PlanningInputError, match="goal"):
        AStarPlanner().plan(_empty(), (0.5, 0.5), (1.0, 2.0, 3.0))  # type: ignore[arg-type]


def test_geodesic_field_on_an_open_grid_is_octile() -> None:
    field = geodesic_distance_field_m(build_costmap(_empty(), NO_INFLATION), (0, 0))
    assert field[3, 5] == pytest.approx(3 * math.sqrt(2.0) + 2.0)
    assert field[9, 9] == pytest.approx(9 * math.sqrt(2.0))


def test_raw_astar_matches_the_independent_geodesic_in_houses() -> None:
    rng = np.random.default_rng(11)
    planner = AStarPlanner(AStarConfig(shortcut=False))
    for seed in range(5):
        costmap = build_costmap(make_house(np.random.default_rng(seed)), planner.config.costmap)
        free = ~costmap.blocked
        for _ in range(3):
            start = random_free_point(rng, free, costmap.spec)
            goal = random_free_point(rng, free, costmap.spec)
            result = planner.plan(costmap, start, goal)
            field = geodesic_distance_field_m(costmap, _cell(costmap.spec, start))
            geo = field[costmap.spec.world_to_cell(*goal)]
            if not math.isfinite(geo):
                assert isinstance(result, PlanFailure)
                continue
            assert isinstance(result, PlanSuccess)
            # The path ends are the exact points, not their cell centres: allow half a cell each.
            assert abs(result.length_m - geo) <= costmap.spec.resolution_m * math.sqrt(2.0)


@pytest.mark.slow
def test_200_random_pairs_are_collision_free_and_near_geodesic() -> None:
    ratios = _check_pairs(AStarPlanner(), n_pairs=200, pairs_per_house=10)
    print(f"A* length / geodesic over {len(ratios)} pairs: max {max(ratios):.3f} mean {np.mean(ratios):.3f}")
    assert max(ratios) <= 1.10


def _check_pairs(planner: AStarPlanner, n_pairs: int, pairs_per_house: int) -> list[float]:
    rng = np.random.default_rng(2024)
    ratios: list[float] = []
    for house in range(n_pairs // pairs_per_house):
        costmap = build_costmap(make_house(np.random.default_rng(100 + house)), planner.config.costmap)
        free = ~costmap.blocked
        for _ in range(pairs_per_house):
            start = random_free_point(rng, free, costmap.spec)
            goal = random_free_point(rng, free, costmap.spec)
            result = planner.plan(costmap, start, goal)
            start_rc = _cell(costmap.spec, start)
            geo = float(geodesic_distance_field_m(costmap, start_rc)[costmap.spec.world_to_cell(*goal)])
            if not math.isfinite(geo):
                assert isinstance(result, PlanFailure)
                assert result.reason is PlanFailureReason.GOAL_UNREACHABLE
                continue
            assert isinstance(result, PlanSuccess), result
            path = result.path_xy_m
            np.testing.assert_allclose(path[0], start)
            np.testing.assert_allclose(path[-1], goal)
            for a, b in itertools.pairwise(path):
                assert not segment_touches_blocked(costmap.blocked, costmap.spec, a, b)
            if geo > 0.5:
                ratios.append(result.length_m / geo)
    assert len(ratios) > n_pairs // 2
    return ratios
