"""Costmap inflation, supercover segment checks, shortcutting, endpoint resolution."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

from finder.errors import ConfigError
from finder.mapping.grid import OCCUPIED, UNKNOWN, GridSpec, OccupancyGrid
from finder.planning.costmap import CostmapConfig, build_costmap
from finder.planning.endpoints import EndpointFailure, approach_point, resolve_endpoints
from finder.planning.lines import densify, segment_is_free, shortcut_path, supercover_cells
from finder.planning.result import PlanFailureReason

SPEC = GridSpec(0.0, 0.0, 1.0, 5, 5)  # 1 m cells: cell (r, c) spans x in [c, c+1), y in [r, r+1)


def _grid(spec: GridSpec, occupied: list[tuple[int, int]], value: int = OCCUPIED) -> OccupancyGrid:
    data = np.zeros(spec.shape, dtype=np.int8)
    for r, c in occupied:
        data[r, c] = value
    return OccupancyGrid(spec, data)


def _cells(rows: np.ndarray, cols: np.ndarray) -> set[tuple[int, int]]:
    return {(int(r), int(c)) for r, c in zip(rows, cols, strict=True)}


def test_inflation_blocks_cells_within_radius_of_an_obstacle_centre() -> None:
    spec = GridSpec(0.0, 0.0, 0.05, 11, 11)
    cm = build_costmap(_grid(spec, [(5, 5)]), CostmapConfig(inflation_radius_m=0.1))
    # Offsets with dr^2 + dc^2 <= 4 cells^2: 1 + 4 + 4 + 4 = 13 cells.
    assert int(cm.blocked.sum()) == 13
    assert cm.blocked[5, 7] and not cm.blocked[6, 7]
    # Clearance: 1 cell centre-to-centre minus half a cell to the obstacle's boundary.
    assert cm.clearance_m[5, 6] == pytest.approx(0.025)
    assert cm.clearance_m[5, 5] == 0.0


@pytest.mark.parametrize("seed", range(6))
def test_clearance_distances_are_exactly_the_euclidean_transforms(seed: int) -> None:
    """The transform runs in float32 (OpenCV) and is restored to scipy's float64 values exactly."""
    rng = np.random.default_rng(seed)
    h, w = (int(v) for v in rng.integers(1, 300, 2))
    obstacles = rng.random((h, w)) < [0.0005, 0.01, 0.3][seed % 3]
    obstacles[rng.integers(h), rng.integers(w)] = True
    spec = GridSpec(0.0, 0.0, 0.05, h, w)
    cm = build_costmap(OccupancyGrid(spec, np.where(obstacles, OCCUPIED, 0).astype(np.int8)))
    expected = np.maximum(ndimage.distance_transform_edt(~obstacles) * 0.05 - 0.025, 0.0)
    assert np.array_equal(cm.clearance_m, np.where(obstacles, 0.0, expected))


def test_unknown_cells_are_free_only_when_configured() -> None:
    grid = _grid(SPEC, [(2, 2)], value=UNKNOWN)
    assert not build_costmap(grid, CostmapConfig(inflation_radius_m=0.0)).blocked.any()
    strict = build_costmap(grid, CostmapConfig(inflation_radius_m=0.0, unknown_is_free=False))
    assert _cells(*np.nonzero(strict.blocked)) == {(2, 2)}


def test_costmap_config_rejects_negative_inflation() -> None:
    with pytest.raises(ConfigError, match="inflation_radius_m"):
        CostmapConfig(inflation_radius_m=-0.1)


def test_supercover_of_a_row_segment_stays_in_the_row() -> None:
    cells = _cells(*supercover_cells(SPEC, np.array([0.5, 2.5]), np.array([3.5, 2.5])))
    assert cells == {(2, 0), (2, 1), (2, 2), (2, 3)}


def test_supercover_of_a_diagonal_includes_corner_touching_cells() -> None:
    cells = _cells(*supercover_cells(SPEC, np.array([0.5, 0.5]), np.array([2.5, 2.5])))
    assert cells == {(0, 0), (1, 1), (2, 2), (0, 1), (1, 0), (1, 2), (2, 1)}


def test_supercover_of_a_shallow_segment() -> None:
    # y rises 1 m over 3 m of x from (0.5, 0.2): crosses y = 1 at x = 2.9 (in column 2).
    cells = _cells(*supercover_cells(SPEC, np.array([0.5, 0.2]), np.array([3.5, 1.2])))
    assert cells == {(0, 0), (0, 1), (0, 2), (1, 2), (1, 3)}


def test_segment_grazing_a_blocked_corner_is_rejected() -> None:
    cm = build_costmap(_grid(SPEC, [(1, 0)]), CostmapConfig(inflation_radius_m=0.0))
    # Passes exactly through the corner (1, 1) shared with the blocked cell (1, 0).
    assert not segment_is_free(cm, np.array([0.5, 0.5]), np.array([1.5, 1.5]))
    assert segment_is_free(cm, np.array([0.5, 0.5]), np.array([4.5, 0.5]))
    # Leaving the grid counts as blocked.
    assert not segment_is_free(cm, np.array([4.5, 4.5]), np.array([5.5, 4.5]))


def test_shortcut_of_an_l_shaped_corridor_keeps_the_corner() -> None:
    blocked = [(r, c) for r in range(1, 5) for c in range(1, 5)]  # free: row 0 and column 0
    cm = build_costmap(_grid(SPEC, blocked), CostmapConfig(inflation_radius_m=0.0))
    path = densify(np.array([[4.5, 0.5], [0.5, 0.5], [0.5, 4.5]]), 1.0)
    assert len(path) == 9
    short = shortcut_path(cm, path)
    np.testing.assert_allclose(short, [[4.5, 0.5], [0.5, 0.5], [0.5, 4.5]])


def test_shortcut_in_open_space_is_a_straight_line() -> None:
    cm = build_costmap(_grid(SPEC, []), CostmapConfig(inflation_radius_m=0.0))
    path = np.array([[0.5, 0.5], [1.5, 1.5], [2.5, 1.5], [3.5, 2.5], [4.5, 4.5]])
    np.testing.assert_allclose(shortcut_path(cm, path), [[0.5, 0.5], [4.5, 4.5]])


def _walled_room() -> OccupancyGrid:
    """10 x 10 cells of 1 m; a closed box of walls around cells 6..8 x 6..8."""
    spec = GridSpec(0.0, 0.0, 1.0, 10, 10)
    walls = [(r, c) for r in range(5, 10) for c in range(5, 10) if r in (5, 9) or c in (5, 9)]
    return _grid(spec, walls)


def test_goal_inside_a_wall_projects_to_the_nearest_reachable_cell() -> None:
    cm = build_costmap(_walled_room(), CostmapConfig(inflation_radius_m=0.0))
    # (7.5, 5.5) is in the box's bottom wall: (4, 7) outside and (6, 7) inside are both 1 m away.
    ends = resolve_endpoints(cm, (0.5, 0.5), (7.5, 5.5), start_escape_m=0.5, goal_projection_m=1.5)
    assert not isinstance(ends, EndpointFailure)
    assert ends.goal_projected and ends.goal_rc == (4, 7)


def test_goal_in_a_closed_room_is_unreachable_even_if_free() -> None:
    cm = build_costmap(_walled_room(), CostmapConfig(inflation_radius_m=0.0))
    ends = resolve_endpoints(cm, (0.5, 0.5), (7.5, 7.5), start_escape_m=0.5, goal_projection_m=3.0)
    assert isinstance(ends, EndpointFailure) and ends.reason is PlanFailureReason.GOAL_UNREACHABLE
    # A goal in the box wall projects to the outside (reachable) side only.
    ends = resolve_endpoints(cm, (0.5, 0.5), (5.5, 7.5), start_escape_m=0.5, goal_projection_m=1.5)
    assert not isinstance(ends, EndpointFailure) and ends.goal_rc == (7, 4)


def test_start_escapes_a_thin_inflation_but_not_a_deep_obstacle() -> None:
    cm = build_costmap(_walled_room(), CostmapConfig(inflation_radius_m=0.0))
    # In the bottom wall, 0.7 m from the centre of free cell (4, 7).
    ends = resolve_endpoints(cm, (7.5, 5.2), (0.5, 0.5), start_escape_m=1.1, goal_projection_m=1.0)
    assert not isinstance(ends, EndpointFailure) and ends.start_projected
    assert ends.start_rc == (4, 7)
    fail = resolve_endpoints(cm, (7.5, 5.5), (0.5, 0.5), start_escape_m=0.5, goal_projection_m=1.0)
    assert isinstance(fail, EndpointFailure) and fail.reason is PlanFailureReason.START_BLOCKED
    out = resolve_endpoints(cm, (-1.0, 0.5), (0.5, 0.5), start_escape_m=0.5, goal_projection_m=1.0)
    assert isinstance(out, EndpointFailure) and out.reason is PlanFailureReason.START_OUTSIDE_MAP


def test_approach_point_is_the_seen_reachable_cell_within_reach_nearest_the_start() -> None:
    spec = GridSpec(0.0, 0.0, 1.0, 10, 10)
    grid = _grid(spec, [(5, 5)])  # the object: cell (5, 5), centre (5.5, 5.5)
    seen = np.ones(spec.shape, dtype=bool)
    seen[6:, :] = False  # never seen north of it
    cm = build_costmap(grid, CostmapConfig(inflation_radius_m=0.0))
    # Within 1.5 m of (5.5, 5.5) and seen: rows 4-5, columns 4-6 but the object. From (9.5, 5.5) the
    # nearest is (5, 6), centre (6.5, 5.5), 3 m away ((4, 6) is 3.16 m).
    assert approach_point(cm, seen, (9.5, 5.5), (5.5, 5.5), [1.5], start_escape_m=0.5) == (6.5, 5.5)
    # From the north-west, through unseen space, still a seen cell: (5, 4), centre (4.5, 5.5).
    assert approach_point(cm, seen, (0.5, 9.5), (5.5, 5.5), [1.5], start_escape_m=0.5) == (4.5, 5.5)
    # Radii in order: from (9.5, 0.5), within 1.5 m the nearest is (4, 6), centre (6.5, 4.5), 5 m away;
    # within 1 m (tried first) only (4, 5), (5, 4) and (5, 6) qualify, and (4, 5) at (5.5, 4.5) is nearest.
    assert approach_point(cm, seen, (9.5, 0.5), (5.5, 5.5), [1.5], start_escape_m=0.5) == (6.5, 4.5)
    assert approach_point(cm, seen, (9.5, 0.5), (5.5, 5.5), [1.0, 1.5], start_escape_m=0.5) == (5.5, 4.5)
    assert approach_point(cm, seen, (9.5, 0.5), (5.5, 5.5), [0.9, 1.5], start_escape_m=0.5) == (6.5, 4.5)  # none in 0.9
    # Only unseen cells within reach: none.
    assert approach_point(cm, np.zeros(spec.shape, dtype=bool), (9.5, 5.5), (5.5, 5.5), [1.5], 0.5) is None


def test_approach_point_ignores_cells_the_start_cannot_reach() -> None:
    spec = GridSpec(0.0, 0.0, 1.0, 10, 10)
    wall = [(r, 7) for r in range(10)]  # a closed wall at x = 7: (5, 6) lies on the far side
    cm = build_costmap(_grid(spec, [(5, 5), *wall]), CostmapConfig(inflation_radius_m=0.0))
    seen = np.ones(spec.shape, dtype=bool)
    assert approach_point(cm, seen, (9.5, 5.5), (5.5, 5.5), [1.5], start_escape_m=0.5) is None
    door = [(r, 7) for r in range(1, 10)]  # the wall open at row 0
    cm = build_costmap(_grid(spec, [(5, 5), *door]), CostmapConfig(inflation_radius_m=0.0))
    assert approach_point(cm, seen, (9.5, 5.5), (5.5, 5.5), [1.5], start_escape_m=0.5) == (6.5, 5.5)


def test_unknown_clearance_by_hand_and_unseen_blocking_near_the_robot_only() -> None:
    spec = GridSpec(0.0, 0.0, 0.05, 40, 40)
    data = np.zeros(spec.shape, dtype=np.int8)
    data[:, 20] = UNKNOWN  # an unseen column at x in [1.00, 1.05)
    cm = build_costmap(OccupancyGrid(spec, data), CostmapConfig(inflation_radius_m=0.0))
    assert not cm.blocked.any()  # unknown is free for the planner by default
    # Four cells away: 4 * 0.05 centre to centre, minus half a cell to the unseen cell's boundary.
    assert cm.unknown_clearance_m[10, 16] == pytest.approx(0.175)
    assert cm.unknown_clearance_m[10, 20] == 0.0
    assert cm.clearance_m[10, 16] == np.inf  # no obstacle anywhere
    # Robot at x = 0.825 (column 16): unseen cells and their 0.1 m margin within 0.5 m are blocked,
    # the robot's own 0.1 m disc is spared, and the unseen column beyond 0.5 m stays free.
    view = cm.blocking_unseen_near(0.825, 0.525, radius_m=0.5, margin_m=0.1, spare_m=0.1)
    assert view.blocked[10, 20] and view.blocked[10, 19] and view.blocked[10, 18]
    assert not view.blocked[10, 17] and not view.blocked[10, 16]  # 0.125 m of margin; the robot's cell
    assert not view.blocked[30, 20]  # 1.0 m from the robot
    assert not cm.blocked.any()  # the costmap itself is unchanged


def test_unknown_clearance_in_a_window_matches_the_whole_grid_inside_and_reads_unseen_outside() -> None:
    spec = GridSpec(0.0, 0.0, 0.05, 80, 80)  # 4 x 4 m
    rng = np.random.default_rng(2)
    data = np.where(rng.random(spec.shape) < 0.02, UNKNOWN, 0).astype(np.int8)
    grid = OccupancyGrid(spec, data)
    whole = build_costmap(grid, CostmapConfig(inflation_radius_m=0.0))
    window = build_costmap(grid, CostmapConfig(inflation_radius_m=0.0), unseen_window=(2.0, 2.0, 1.0))
    rows, cols = spec.clipped_window(1.3, 1.3, 2.7, 2.7)  # 0.3 m inside the window's edge
    inner = whole.unknown_clearance_m[rows, cols] < 0.3  # distances below that are exact
    assert np.array_equal(window.unknown_clearance_m[rows, cols][inner], whole.unknown_clearance_m[rows, cols][inner])
    r, c = (int(v) for v in spec.world_to_cell(0.2, 0.2))
    assert window.unknown_clearance_m[r, c] == 0.0 and np.array_equal(window.blocked, whole.blocked)
    assert spec.clipped_window(5.0, 5.0, 6.0, 6.0) == (slice(80, 80), slice(80, 80))  # off the grid: empty
