"""Frontiers on hand-drawn grids: grouping, size threshold, pockets, midpoint, value, order."""

import numpy as np

from finder.mapping.frontiers import FrontierConfig, absorb_small_pockets, find_frontiers, frontier_cells
from finder.mapping.grid import GridSpec
from finder.mapping.visibility import Window
from finder.types import Pose2D

SPEC = GridSpec(0.0, 0.0, 0.1, 10, 12)
CFG = FrontierConfig(min_frontier_cells=3, min_unknown_pocket_cells=5, value_radius_m=0.1)


def _maps(free: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return free, ~free


def test_half_known_grid_has_one_straight_frontier() -> None:
    free = np.zeros(SPEC.shape, bool)
    free[:, :5] = True
    unified = np.zeros(SPEC.shape, np.float32)
    unified[:, 4] = np.arange(10)  # value grows with the row
    (f,) = find_frontiers(SPEC, *_maps(free), unified, Pose2D(0.05, 0.05, 0.0), CFG)
    assert f.size_cells == 10 and set(f.cells_rc[:, 1].tolist()) == {4}
    # Centroid row 4.5 -> nearest member row 4 (first of the tie); cell centre (0.45, 0.45).
    assert (f.x_m, f.y_m) == (np.float64(0.45), np.float64(0.45))
    assert f.value == 5.0  # best explored cell within one cell of row 4: row 5
    assert np.isclose(f.distance_m, np.hypot(0.4, 0.4))


def test_median_read_out_takes_every_cell_of_the_disc() -> None:
    free = np.zeros(SPEC.shape, bool)
    free[:, :5] = True
    unified = np.zeros(SPEC.shape, np.float32)
    unified[:, 4] = np.arange(10)
    median = FrontierConfig(min_frontier_cells=3, min_unknown_pocket_cells=5, value_radius_m=0.1,
                            value_reduction="median")
    (f,) = find_frontiers(SPEC, *_maps(free), unified, Pose2D(0.05, 0.05, 0.0), median)
    # Midpoint (4, 4); the disc of one cell: (3,4) 3, (4,3) 0, (4,4) 4, (4,5) 0 (unknown, counted), (5,4) 5.
    assert f.value == 3.0
    # Restricted to the explored columns 0-4, the median still sees the unseen cells of its disc.
    wide = FrontierConfig(min_frontier_cells=3, min_unknown_pocket_cells=5, value_radius_m=0.3,
                          value_reduction="median")
    unified[:, 5:] = 9.0  # unseen, but the map holds a value there (the fused map's "outside")
    full = find_frontiers(SPEC, *_maps(free), unified, Pose2D(0.05, 0.05, 0.0), wide)
    windowed = find_frontiers(SPEC, *_maps(free), unified, Pose2D(0.05, 0.05, 0.0), wide, Window(0, 0, 10, 5))
    # Disc of 3 cells: 11 zeros (columns 1-3), 1..7 (column 4), 11 nines (columns 5-7): median 4. Cut at
    # a one-cell ring, as for "max", it would hold 5 nines only and give 1.
    assert [f.value for f in windowed] == [f.value for f in full] == [4.0]


def test_small_frontiers_are_dropped_and_small_pockets_absorbed() -> None:
    free = np.ones(SPEC.shape, bool)
    free[4:6, 4:6] = False  # a 2 x 2 unknown pocket: 4 cells < 5 -> treated as explored
    free[0, 10:12] = False  # a 2-cell unknown notch touching the border: kept, but its frontier
    unified = np.zeros(SPEC.shape, np.float32)  # (3 cells: (0,9), (1,10), (1,11)) survives
    assert absorb_small_pockets(~free, 5)[4:6, 4:6].sum() == 0
    assert absorb_small_pockets(~free, 5)[0, 10:12].all()
    found = find_frontiers(SPEC, *_maps(free), unified, Pose2D(0.0, 0.0, 0.0), CFG)
    assert len(found) == 1 and found[0].size_cells == 3
    assert find_frontiers(SPEC, *_maps(free), unified, Pose2D(0.0, 0.0, 0.0), FrontierConfig(4, 5, 0.1)) == []
    assert frontier_cells(free, ~free)[3:7, 3:7].sum() == 8  # without absorption the pocket would count


def test_frontiers_sorted_by_value_then_distance_and_window_matches_full_map() -> None:
    free = np.zeros(SPEC.shape, bool)
    free[2:8, 2:10] = True  # a known rectangle: its whole outline is one frontier
    free[2:8, 5] = False  # split it with an unknown column into two rectangles
    unified = np.zeros(SPEC.shape, np.float32)
    unified[2:8, 6:10] = 2.0
    pose = Pose2D(0.0, 0.0, 0.0)
    full = find_frontiers(SPEC, *_maps(free), unified, pose, CFG)
    assert [f.value for f in full] == [2.0, 0.0]
    windowed = find_frontiers(SPEC, *_maps(free), unified, pose, CFG, Window(2, 2, 6, 8))
    assert len(windowed) == len(full)
    for a, b in zip(full, windowed, strict=True):
        assert (a.value, a.size_cells) == (b.value, b.size_cells)
        assert np.isclose(a.x_m, b.x_m) and np.isclose(a.y_m, b.y_m)
        assert np.array_equal(a.cells_rc, b.cells_rc)
    unified[:] = 0.0  # equal values: the nearer frontier first
    tied = find_frontiers(SPEC, *_maps(free), unified, pose, CFG)
    assert tied[0].distance_m < tied[1].distance_m
