"""OMPL planner: one-cell walls, determinism, typed failures, 200 random pairs in houses."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from finder.errors import ConfigError
from finder.mapping.grid import OCCUPIED, GridSpec, OccupancyGrid
from finder.planning.astar import AStarConfig, AStarPlanner
from finder.planning.costmap import Costmap, CostmapConfig, build_costmap
from finder.planning.fallback import FallbackPlanner
from finder.planning.geodesic import geodesic_distance_field_m
from finder.planning.ompl_planner import OmplConfig, OmplPlanner
from finder.planning.result import XY, PlanFailure, PlanFailureReason, PlanResult, PlanSuccess
from finder.types import Pose2D

from .synthetic_houses import make_house, random_free_point, segment_touches_blocked


def _one_cell_wall() -> OccupancyGrid:
    """20 x 20 m at 5 cm with a one-cell (5 cm) wall at x = 0 and a 0.5 m door near the top."""
    spec = GridSpec.centered(20.0, 20.0, 0.05)
    data = np.zeros(spec.shape, dtype=np.int8)
    data[:, 200] = OCCUPIED
    data[360:370, 200] = 0
    return OccupancyGrid(spec, data)


def _assert_free(costmap: Costmap, path: np.ndarray) -> None:
    for a, b in itertools.pairwise(path):
        assert not segment_touches_blocked(costmap.blocked, costmap.spec, a, b), (a, b)


def test_path_across_a_one_cell_wall_goes_through_the_door() -> None:
    costmap = build_costmap(_one_cell_wall(), CostmapConfig(inflation_radius_m=0.0))
    result = OmplPlanner(rng=np.random.default_rng(1)).plan(costmap, (-5.0, -5.0), (5.0, -5.0))
    assert isinstance(result, PlanSuccess)
    _assert_free(costmap, result.path_xy_m)
    # The door spans y in [8.0, 8.5): the shortest way is about 2 * hypot(5, 13.25).
    assert result.length_m == pytest.approx(2 * math.hypot(5.0, 13.25), rel=0.05)


def test_same_generator_state_gives_the_same_path() -> None:
    grid = make_house(np.random.default_rng(0))
    a = OmplPlanner(rng=np.random.default_rng(3)).plan(grid, (-4.0, -4.0), (4.0, 4.0))
    b = OmplPlanner(rng=np.random.default_rng(3)).plan(grid, (-4.0, -4.0), (4.0, 4.0))
    assert isinstance(a, PlanSuccess) and isinstance(b, PlanSuccess)
    np.testing.assert_array_equal(a.path_xy_m, b.path_xy_m)


def test_unreachable_goal_fails_typed_within_the_budget() -> None:
    grid = _one_cell_wall()
    data = grid.data.copy()
    data[360:370, 200] = OCCUPIED  # close the door
    config = OmplConfig(time_budget_s=1.0)
    result = OmplPlanner(config).plan(OccupancyGrid(grid.spec, data), Pose2D(-5.0, 0.0, 0.0), (5.0, 0.0))
    assert isinstance(result, PlanFailure) and result.reason is PlanFailureReason.GOAL_UNREACHABLE
    assert result.planning_time_s <= config.time_budget_s


def test_goal_in_a_wall_is_projected() -> None:
    result = OmplPlanner().plan(_one_cell_wall(), (-5.0, 8.2), (0.02, 5.0))
    assert isinstance(result, PlanSuccess) and result.goal_projected
    assert abs(result.goal_xy_m[0]) < 0.5 and abs(result.goal_xy_m[1] - 5.0) < 0.5


def test_config_errors_name_the_field() -> None:
    with pytest.raises(ConfigError, match="planner"):
        OmplConfig(planner="dijkstra")  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match="validity_resolution_cells"):
        OmplConfig(validity_resolution_cells=1.0)


class _AlwaysTimesOut:
    name = "stub"

    def plan(self, grid: OccupancyGrid | Costmap, start: Pose2D | XY, goal: XY) -> PlanResult:
        return PlanFailure(PlanFailureReason.TIMEOUT, "stub", 0.25, self.name)


def test_fallback_asks_the_second_planner_after_a_timeout() -> None:
    planner = FallbackPlanner(
        _AlwaysTimesOut(), AStarPlanner(AStarConfig(costmap=CostmapConfig(inflation_radius_m=0.0)))
    )
    result = planner.plan(_one_cell_wall(), (-5.0, 0.0), (5.0, 0.0))
    assert isinstance(result, PlanSuccess) and result.planner == "astar"
    assert result.planning_time_s >= 0.25


@pytest.mark.parametrize("planner_name", ["rrtconnect", "prmstar"])
def test_other_planners_respect_walls(planner_name: str) -> None:
    costmap = build_costmap(_one_cell_wall())
    planner = OmplPlanner(OmplConfig(planner=planner_name, time_budget_s=0.5), np.random.default_rng(0))  # type: ignore[arg-type]
    result = planner.plan(costmap, (-2.0, 7.0), (2.0, 7.0))
    assert isinstance(result, PlanSuccess)
    _assert_free(costmap, result.path_xy_m)


@pytest.mark.slow
def test_200_random_pairs_are_collision_free_and_near_geodesic() -> None:
    # A wall-clock budget: 0.3 s timed out 14 of 200 plans on a machine busy with a benchmark; this test is
    # about the paths, so it gives the planner room (the planning benchmark measures its speed).
    planner = OmplPlanner(OmplConfig(time_budget_s=1.0), np.random.default_rng(99))
    rng = np.random.default_rng(2025)
    ratios: list[float] = []
    timeouts = 0
    for house in range(20):
        costmap = build_costmap(make_house(np.random.default_rng(300 + house)), planner.config.costmap)
        free = ~costmap.blocked
        for _ in range(10):
            start, goal = random_free_point(rng, free, costmap.spec), random_free_point(rng, free, costmap.spec)
            result = planner.plan(costmap, start, goal)
            r, c = costmap.spec.world_to_cell(*start)
            geo = float(geodesic_distance_field_m(costmap, (int(r), int(c)))[costmap.spec.world_to_cell(*goal)])
            if isinstance(result, PlanFailure):
                assert result.reason in (PlanFailureReason.GOAL_UNREACHABLE, PlanFailureReason.TIMEOUT)
                assert (result.reason is PlanFailureReason.GOAL_UNREACHABLE) == (not math.isfinite(geo))
                timeouts += result.reason is PlanFailureReason.TIMEOUT
                continue
            _assert_free(costmap, result.path_xy_m)
            if geo > 0.5:
                ratios.append(result.length_m / geo)
    print(f"OMPL length / geodesic over {len(ratios)} pairs: max {max(ratios):.3f} mean {np.mean(ratios):.3f}")
    print(f"OMPL timeouts: {timeouts}")
    assert len(ratios) > 150
    assert timeouts <= 10
    assert max(ratios) <= 1.10
