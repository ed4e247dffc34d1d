"""Occupancy: log-odds by hand, speckle robustness, inflation, OccupancyGrid semantics."""

import numpy as np
import pytest

from finder.errors import ConfigError
from finder.mapping.grid import GridSpec
from finder.mapping.occupancy import OccupancyConfig, OccupancyMap
from finder.mapping.projection import DepthProjector, FrameError
from finder.mapping.visibility import Visibility, VisibilityConfig, Window, compute_visibility
from finder.types import Pose2D, RgbdFrame

from .scenes import KINECT_320, camera_pose, frame

SPEC = GridSpec.centered(20.0, 20.0)
SMALL = GridSpec(0.0, 0.0, 0.05, 5, 5)


def _vis(seen: list[int], hits: list[int]) -> Visibility:
    return Visibility(Window(0, 0, 5, 5), np.array(seen), np.ones(len(seen), np.float32), np.array(hits, np.int64))


def test_log_odds_sequence_by_hand() -> None:
    occ = OccupancyMap(SMALL)
    occ.integrate(_vis([12, 13], [12]))  # cell 12 hit (hit wins over seen), 13 seen free
    g = occ.grid().data.reshape(-1)
    # sigmoid(0.85) = 0.7006 -> 70; sigmoid(-0.4) = 0.401 -> 40; never seen -> -1.
    assert (g[12], g[13], g[0]) == (70, 40, -1)
    expected = [61, 51, 41]  # 0.45, 0.05, -0.35 after one, two, three misses
    for value in expected:
        occ.integrate(_vis([12], []))
        assert occ.grid().data.reshape(-1)[12] == value
    assert not occ.occupied().reshape(-1)[12] and occ.free().reshape(-1)[12]
    for _ in range(20):  # clamped at log_odds_min = -2 -> sigmoid = 0.119
        occ.integrate(_vis([13], []))
    assert occ.grid().data.reshape(-1)[13] == 12


def test_single_noisy_pixel_makes_no_wall_but_two_points_do() -> None:
    T = camera_pose(0.025, 0.025, 0.0)
    clean = frame([], T)
    depth = clean.depth_m.copy()
    depth[121, 161] = 2.0  # a pixel near the horizon (no floor return) reports 2 m: a 0.3 m high point
    noisy = RgbdFrame(0.0, clean.rgb, depth, KINECT_320, T, 0.4, 4.0)

    def occupied_cells(f: RgbdFrame, cfg: OccupancyConfig) -> int:
        occ = OccupancyMap(SPEC, cfg)
        proj = DepthProjector(2).project(f)
        obstacle, hits = occ.obstacle_hits(proj)
        occ.integrate(compute_visibility(SPEC, proj, obstacle, hits, VisibilityConfig()))
        return int(occ.occupied().sum())

    assert occupied_cells(noisy, OccupancyConfig()) == 0
    assert occupied_cells(noisy, OccupancyConfig(min_points_per_cell=1)) == 1  # the gate is what saves us
    depth[121, 163] = 2.0  # a second point in the same 5 cm cell is a real (if small) obstacle
    two = RgbdFrame(0.0, clean.rgb, depth, KINECT_320, T, 0.4, 4.0)
    assert occupied_cells(two, OccupancyConfig()) == 1


def test_inflation_is_a_disk_of_the_robot_radius() -> None:
    spec = GridSpec(0.0, 0.0, 0.05, 21, 21)
    occ = OccupancyMap(spec)
    occ.integrate(Visibility(Window(0, 0, 21, 21), np.zeros(0, np.int64), np.zeros(0, np.float32), np.array([220])))
    assert occ.occupied().sum() == 1
    # 0.18 m = 3.6 cells -> radius 3: 7 + 2*5 + 2*5 + 2*1 = 29 cells with dx^2 + dy^2 <= 9.
    assert occ.inflated_obstacles().sum() == 29
    assert occ.inflated_obstacles(0.0).sum() == 1
    assert occ.navigable().sum() == 0  # nothing else is known free


def test_grid_semantics_and_errors() -> None:
    g = OccupancyMap(SPEC).grid()
    assert g.data.dtype == np.int8 and np.all(g.data == -1) and g.spec == SPEC
    with pytest.raises(ConfigError, match="obstacle_min_z_m"):
        OccupancyConfig(obstacle_min_z_m=1.0, obstacle_max_z_m=0.5)
    with pytest.raises(ConfigError, match="min_points_per_cell"):
        OccupancyConfig(min_points_per_cell=0)
    bad = frame([], camera_pose(0.0, 0.0, 0.0))
    wrong = RgbdFrame(0.0, bad.rgb, bad.depth_m[:100], KINECT_320, bad.T_world_camera, 0.4, 4.0)
    with pytest.raises(FrameError, match="depth_m shape"):
        DepthProjector(2).project(wrong)
    down = RgbdFrame(0.0, bad.rgb, bad.depth_m, KINECT_320, np.eye(4) @ np.diag([1, -1, -1, 1]), 0.4, 4.0)
    with pytest.raises(FrameError, match="optical axis"):
        DepthProjector(2).project(down)


def test_the_footprint_is_marked_seen_and_free_and_nothing_else() -> None:
    occ = OccupancyMap(SMALL, OccupancyConfig(robot_radius_m=0.06))
    occ.integrate(_vis([12], [12]))  # an obstacle hit at the centre cell (0.125, 0.125)
    occ.clear_footprint(Pose2D(0.125, 0.125, 0.0))
    g = occ.grid().data
    # Centres within 0.06 m of the centre cell's centre: itself and its 4 neighbours (0.05 m away);
    # the diagonal ones (0.0707 m) stay unseen.
    assert {(int(r), int(c)) for r, c in zip(*np.nonzero(g >= 0), strict=True)} == {
        (2, 2), (1, 2), (3, 2), (2, 1), (2, 3)
    }
    assert g[2, 2] == 40 and not occ.occupied()[2, 2]  # the robot stands there: the hit is gone
    assert occ.explored_window() is not None


def test_clearing_a_disc_frees_its_obstacles_and_leaves_the_rest() -> None:
    occ = OccupancyMap(SMALL)
    occ.integrate(_vis([12, 14], [12, 14]))  # hits at (2, 2) and (2, 4)
    occ.clear_disc(Pose2D(0.125, 0.125, 0.0), 0.06)  # the centre of cell (2, 2)
    assert not occ.occupied()[2, 2] and occ.free()[2, 2]  # 50% would still read as an obstacle
    assert occ.occupied()[2, 4]  # 0.1 m away: outside the disc
    assert occ.grid().data[1, 2] == -1  # never seen stays unknown
