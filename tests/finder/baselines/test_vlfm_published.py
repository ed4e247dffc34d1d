"""The VLFM-style baseline against VLFM's published rules, worked out by hand (``bdaiinstitute/vlfm``:
``vlfm/mapping/value_map.py``, ``vlfm/utils/img_utils.py``, ``vlfm/policy/itm_policy.py``).

- frontier value: the median of the value-map cells above 0 within 0.5 m of the frontier point,
  -1 when there are none, on the value map itself (not rescaled);
- frontier choice: the last frontier (the same point, or the nearest within 0.5 m) is kept while its
  value + 0.01 exceeds its last value, else the best is taken; no margin against the best, no
  commitment, no distance term. VLFM's cycle check (``AcyclicEnforcer``) compares fresh objects
  that define no equality, so it never fires; the project has none, which behaves the same;
- cone: the FOV sector cut at each image column's farthest depth, the sector's edge included with
  the floor confidence 0.25; the update V = (C V + c S) / (C + c), ignoring c < 0.35 below C.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from finder.agent.frontier_selection import FrontierSelector, UnifiedValueScorer
from finder.mapping.frontiers import FrontierConfig, find_frontiers
from finder.mapping.grid import GridSpec
from finder.mapping.maps import FinderMaps
from finder.mapping.projection import ProjectedDepth
from finder.mapping.scene_map import SceneToObjectMap
from finder.mapping.value_cone import column_depth_cone
from finder.method_config import MethodConfig, resolved
from finder.perception.text_embedders import HashingEmbedder
from finder.types import Pose2D
from tests.finder.agent.fakes import frontier

VLFM = resolved(MethodConfig("vlfm"))
DOOR = GridSpec(0.0, 0.0, 0.05, 30, 30)  # 5 cm cells: VLFM's 0.5 m disc is 10 cells, 317 of them
ORIGIN = Pose2D(0.0, 0.0, 0.0)


def _doorway() -> tuple[np.ndarray, np.ndarray]:
    """A room (rows 0-13) with a wall on row 14 open at columns 10-19; rows 15 on unknown."""
    free = np.zeros(DOOR.shape, bool)
    free[:14] = True
    free[14, 10:20] = True
    unknown = np.zeros(DOOR.shape, bool)
    unknown[15:] = True
    return free, unknown


def test_doorway_frontier_with_half_its_disc_unseen_reads_the_seen_cells_only() -> None:
    free, unknown = _doorway()
    value = np.zeros(DOOR.shape, np.float32)
    value[:14] = 0.647  # the room side seen; the door row and everything beyond it hold 0 (unseen)
    (f,) = find_frontiers(DOOR, free, unknown, value, ORIGIN, VLFM.maps.frontier)
    # Door cells (14, 10..19): centroid column 14.5, the first of the tie, (14, 14), is the midpoint.
    # Its disc: rows 4..13 (148 cells at 0.647) and rows 14..24 (169 cells at 0): the median of every
    # cell is 0, the median of the cells above 0 is 0.647.
    assert f.size_cells == 10 and f.value == pytest.approx(0.647)
    every_cell = FrontierConfig(value_radius_m=0.5, value_reduction="median")  # the rule this project had
    assert find_frontiers(DOOR, free, unknown, value, ORIGIN, every_cell)[0].value == 0.0


def test_frontier_value_is_the_median_of_two_seen_values_and_minus_one_with_none() -> None:
    free, unknown = _doorway()
    value = np.zeros(DOOR.shape, np.float32)
    value[4:12] = 0.4  # disc rows 4..11: 1 + 9 + 13 + 15 + 17 + 17 + 19 + 19 = 110 cells
    value[12:14] = 0.9  # disc rows 12, 13: 19 + 19 = 38 cells; 148 in all, the 74th and 75th are 0.4
    (f,) = find_frontiers(DOOR, free, unknown, value, ORIGIN, VLFM.maps.frontier)
    assert f.value == pytest.approx(0.4)
    value[12:14] = 0.9
    value[4:12] = 0.0
    value[:12] = -0.2  # seen but not above 0: left out as VLFM's "> 0" filter leaves them
    (f,) = find_frontiers(DOOR, free, unknown, value, ORIGIN, VLFM.maps.frontier)
    assert f.value == pytest.approx(0.9)
    (f,) = find_frontiers(DOOR, free, unknown, np.zeros(DOOR.shape, np.float32), ORIGIN, VLFM.maps.frontier)
    assert f.value == -1.0


def test_the_read_out_reads_the_value_map_itself_not_its_rescaling() -> None:
    maps = FinderMaps(DOOR, HashingEmbedder(), ("tv",), VLFM.maps)
    maps.scene.values[0, :14] = 0.4
    maps.scene.values[0, 0, 0] = 0.8  # the map's maximum, outside the disc
    assert np.array_equal(maps.frontier_value_map(), maps.scene.values[0])
    finder = FinderMaps(DOOR, HashingEmbedder(), ("tv",))
    assert finder.config.frontier.value_map == "unified"


def _vlfm_selector() -> FrontierSelector:
    return FrontierSelector(UnifiedValueScorer(distance_weight_per_m=0.0), VLFM.selector)


def test_the_last_frontier_is_kept_while_its_value_plus_0_01_exceeds_its_last_value() -> None:
    sel = _vlfm_selector()
    first = sel.select([frontier(1.0, 0.0, 0.50), frontier(0.0, 2.0, 0.60)], ORIGIN)
    assert first is not None and (first.frontier.x_m, first.frontier.y_m) == (0.0, 2.0)
    # The last point moved 0.3 m and lost 0.005: 0.595 + 0.01 > 0.60, kept although 0.9 is on offer.
    kept = sel.select([frontier(1.0, 0.0, 0.90), frontier(0.3, 2.0, 0.595)], ORIGIN)
    assert kept is not None and kept.kept and kept.frontier.x_m == 0.3
    # Its last value is now 0.595: a drop to 0.585 (+ 0.01 = 0.595, not above) gives it up.
    switched = sel.select([frontier(1.0, 0.0, 0.90), frontier(0.3, 2.0, 0.585)], ORIGIN)
    assert switched is not None and not switched.kept and switched.frontier.x_m == 1.0
    # No commitment: the next selection may leave it at once; no margin: a point 0.6 m off is another.
    again = sel.select([frontier(1.0, 0.0, 0.30), frontier(1.6, 0.0, 0.31)], ORIGIN)
    assert again is not None and again.frontier.x_m == 1.6


def test_no_distance_term_and_no_cycle_check() -> None:
    sel = _vlfm_selector()
    near, far = frontier(0.5, 0.0, 0.7), frontier(5.0, 0.0, 0.7001)
    choice = sel.select([near, far], ORIGIN)
    assert choice is not None and choice.frontier is far and choice.score == pytest.approx(0.7001)
    sel.reset_current()  # the same state and choice again: VLFM's cycle check would not stop it either
    again = sel.select([near, far], ORIGIN)
    assert again is not None and again.frontier is far


def _projection(points_fwd_lat: list[tuple[float, float]], far_bearings: list[float]) -> ProjectedDepth:
    """A level camera at (0, 0) looking along +x, 90 deg FOV, 3 m range, seeing the given points."""
    pts = np.array([[x, y, 0.3] for x, y in points_fwd_lat])
    none = np.zeros(len(pts), np.int64)
    return ProjectedDepth(
        points_world=pts,
        u_px=none,
        v_px=none,
        range_xy_m=np.hypot(pts[:, 0], pts[:, 1]),
        bearing_rad=np.arctan2(pts[:, 1], pts[:, 0]),
        camera_x_m=0.0,
        camera_y_m=0.0,
        camera_z_m=0.3,
        camera_yaw_rad=0.0,
        hfov_rad=math.pi / 2,
        max_range_m=3.0,
        invalid_bearings_rad=np.array(far_bearings),
        image_shape=(1, 2),
    )


def test_the_cone_reaches_each_columns_farthest_depth_through_nearer_obstacles() -> None:
    spec = GridSpec(-4.0, -4.0, 0.5, 16, 16)  # cell centres on the quarter metres
    # Right column (bearings -45..0 deg): a chair at 1 m and the wall above it at 2 m forward.
    # Left column (0..45 deg): no return at all (a corridor beyond range): the 3 m range.
    proj = _projection([(1.0, -0.25), (2.0, -0.75)], far_bearings=[0.3])
    flat, cone = column_depth_cone(spec, proj, n_columns=2)
    rows, cols = np.divmod(flat, spec.width_cells)
    xs, ys = spec.cell_to_world(rows, cols)
    lit = {(round(float(x), 2), round(float(y), 2)) for x, y in zip(xs, ys, strict=True)}
    assert (1.25, -0.25) in lit and (1.75, -0.25) in lit  # behind the chair, nearer than the wall
    assert (2.25, -0.25) not in lit  # beyond the right column's 2 m
    assert (2.75, 0.25) in lit and (2.75, 1.25) not in lit  # left: to the 3 m circle (2.75^2 + 1.25^2 > 9)
    assert (1.25, 1.25) in lit  # on the sector's edge (45 deg) exactly
    sto = SceneToObjectMap(spec, ("tv",), VLFM.maps.scene_to_object)
    sto.update(flat, cone, np.array([0.5], np.float32))
    r, c = (int(v) for v in spec.world_to_cell(1.25, 1.25))
    assert sto.confidence[r, c] == pytest.approx(0.25) and sto.values[0, r, c] == pytest.approx(0.5)  # floor 0.25


def test_the_update_is_vlfms_confidence_weighted_average() -> None:
    spec = GridSpec(0.0, 0.0, 1.0, 1, 1)
    sto = SceneToObjectMap(spec, ("tv",), VLFM.maps.scene_to_object)
    idx = np.array([0], np.int64)
    sto.update(idx, np.array([1.0], np.float32), np.array([0.5], np.float32))  # c = 1: V 0.5, C 1
    sto.update(idx, np.array([0.0], np.float32) + np.finfo(np.float32).tiny, np.array([0.9], np.float32))
    assert sto.values[0, 0, 0] == pytest.approx(0.5)  # c = 0.25 < 0.35 and < C = 1: ignored
    sto.update(idx, np.array([1.0 / 3.0], np.float32), np.array([0.9], np.float32))  # c = 0.25 + 0.25 = 0.5
    assert sto.values[0, 0, 0] == pytest.approx((1.0 * 0.5 + 0.5 * 0.9) / 1.5)
    assert sto.confidence[0, 0] == pytest.approx((1.0 + 0.25) / 1.5)
