"""The FOV cone: cos^2 profile, symmetry, range and occlusion by depth."""

import math

import numpy as np
import pytest

from finder.mapping.grid import GridSpec
from finder.mapping.occupancy import OccupancyMap
from finder.mapping.projection import DepthProjector, ProjectedDepth
from finder.mapping.visibility import Visibility, VisibilityConfig, bin_ranges, compute_visibility, cone_weight
from finder.types import RgbdFrame

from .scenes import KINECT_320, Box, camera_pose, frame, render, wall_x

SPEC = GridSpec.centered(20.0, 20.0)
HFOV = KINECT_320.hfov_rad


def test_cone_profile_by_hand() -> None:
    theta = np.array([0.0, HFOV / 4, -HFOV / 4, HFOV / 2, -HFOV / 2, HFOV / 2 + 0.01, math.pi])
    # cos^2(0) = 1; cos^2(pi/4) = 0.5; cos^2(pi/2) = 0; outside the FOV 0.
    np.testing.assert_allclose(cone_weight(theta, HFOV), [1.0, 0.5, 0.5, 0.0, 0.0, 0.0, 0.0], atol=1e-12)


def _see(boxes: list[Box], stride: int = 1, yaw: float = 0.0, cfg: VisibilityConfig | None = None) -> Visibility:
    occ = OccupancyMap(SPEC)
    proj = DepthProjector(stride).project(frame(boxes, camera_pose(0.025, 0.025, yaw)))
    obstacle, hits = occ.obstacle_hits(proj)
    return compute_visibility(SPEC, proj, obstacle, hits, cfg or VisibilityConfig())


def _cone_image(vis: Visibility) -> np.ndarray:
    img = np.full(SPEC.height_cells * SPEC.width_cells, -1.0)
    img[vis.flat_index] = vis.cone
    return img.reshape(SPEC.shape)


def test_cone_on_open_floor_is_symmetric_one_on_axis_and_bounded_by_range() -> None:
    img = _cone_image(_see([]))
    row, col = SPEC.world_to_cell(0.025, 0.025)
    ahead = img[row, col + 1 : col + 60]
    assert np.all(ahead > 0.999)  # cells on the optical axis
    # Mirror symmetry about the axis (the camera sits on a cell centre, stride 1 is symmetric).
    for d in range(1, 40):
        np.testing.assert_allclose(img[row + d], img[row - d], atol=1e-5)
    seen_r, seen_c = np.nonzero(img >= 0)
    x, y = SPEC.cell_to_world(seen_r, seen_c)
    assert np.hypot(x - 0.025, y - 0.025).max() < 4.0  # nothing beyond max range
    assert np.all(x >= 0.025)  # nothing behind the camera
    # Near the FOV edge the weight goes to 0: the widest seen bearing has a tiny weight.
    assert img[img >= 0].min() < 0.01


def test_nothing_behind_an_obstacle_is_seen_and_the_obstacle_has_zero_cone() -> None:
    vis = _see([wall_x(2.025, -3.0, 3.0)])
    img = _cone_image(vis)
    row, _ = SPEC.world_to_cell(0.025, 0.025)
    _, c_wall = SPEC.world_to_cell(2.025, 0.0)
    assert np.all(img[:, c_wall + 1 :] < 0)  # behind the wall: never seen
    assert np.all(img[row, c_wall - 30 : c_wall] > 0.99)  # in front, on the axis
    assert row * SPEC.width_cells + c_wall in set(vis.hit_flat_index.tolist())
    assert img[row, c_wall] <= 0.0  # the obstacle cell: seen as a hit, zero confidence


def test_invalid_far_pixels_clear_to_max_range_only_when_configured() -> None:
    # Returns stop at 1.5 m (e.g. a dark floor) although the sensor range is 4 m.
    T = camera_pose(0.025, 0.025, 0.0)
    depth, _ = render([], T, max_range_m=1.5)
    f = RgbdFrame(0.0, np.zeros((240, 320, 3), np.uint8), depth, KINECT_320, T, 0.4, 4.0)

    def farthest_seen(cfg: VisibilityConfig) -> float:
        occ = OccupancyMap(SPEC)
        proj = DepthProjector(2).project(f)
        vis = compute_visibility(SPEC, proj, *occ.obstacle_hits(proj), cfg)
        x, y = SPEC.cell_to_world(*np.divmod(vis.flat_index, SPEC.width_cells))
        return float(np.hypot(x - 0.025, y - 0.025).max())

    # 1.5 m is z-depth: at the FOV edge that is 1.5 / cos(28.5 deg) = 1.71 m away horizontally.
    assert farthest_seen(VisibilityConfig()) < 1.5 / math.cos(HFOV / 2) + 0.01
    assert farthest_seen(VisibilityConfig(clear_invalid_to_max_range=True)) > 3.9
    with pytest.raises(ValueError, match="n_bearing_bins"):
        VisibilityConfig(n_bearing_bins=0)


def _one_point_projection(point: tuple[float, float, float], camera_z_m: float) -> ProjectedDepth:
    x, y, z = point
    return ProjectedDepth(
        points_world=np.array([[x, y, z]]), u_px=np.zeros(1, np.int64), v_px=np.zeros(1, np.int64),
        range_xy_m=np.array([math.hypot(x, y)]), bearing_rad=np.array([math.atan2(y, x)]),
        camera_x_m=0.0, camera_y_m=0.0, camera_z_m=camera_z_m, camera_yaw_rad=0.0, hfov_rad=HFOV,
        max_range_m=4.0, invalid_bearings_rad=np.zeros(0), image_shape=(1, 1),
    )


def test_a_ray_above_the_obstacle_band_proves_empty_only_the_ground_it_crosses_inside_the_band() -> None:
    # Camera 0.3 m up, a wall point 3 m ahead at 1.3 m: the ray climbs 1/3 m per metre and leaves
    # the band (top 0.5 m) after (0.5 - 0.3) / (1.3 - 0.3) * 3 = 0.6 m. A low armchair beyond that,
    # inside the Kinect's blind 0.8 m, must not be cleared by it.
    proj = _one_point_projection((3.0, 0.0, 1.3), camera_z_m=0.3)
    no_hit = np.zeros(1, dtype=bool)
    ranges, _ = bin_ranges(proj, no_hit, VisibilityConfig(n_bearing_bins=1), band_top_z_m=0.5)
    assert ranges[0] == pytest.approx(0.6)
    ranges, _ = bin_ranges(proj, no_hit, VisibilityConfig(n_bearing_bins=1))
    assert ranges[0] == pytest.approx(3.0)  # without a band: the whole ray
    floor = _one_point_projection((2.0, 0.0, 0.0), camera_z_m=0.3)  # rays down to the floor stay in the band
    ranges, _ = bin_ranges(floor, no_hit, VisibilityConfig(n_bearing_bins=1), band_top_z_m=0.5)
    assert ranges[0] == pytest.approx(2.0)


def _kinect_frame(boxes: list[Box], min_range_m: float = 0.8) -> RgbdFrame:
    T = camera_pose(0.025, 0.025, 0.0, height_m=0.39)  # the TurtleBot2's Kinect height
    depth, _ = render(boxes, T, min_range_m=min_range_m)
    return RgbdFrame(0.0, np.zeros((240, 320, 3), np.uint8), depth, KINECT_320, T, min_range_m, 4.0)


def test_a_wall_inside_the_minimum_range_leaves_blind_evidence_up_to_that_range() -> None:
    # The wall 0.5 m ahead fills the view with no-return pixels whose rays would have met the floor
    # 1.0-4.0 m away: something stands nearer than 0.8 m. Never-seen cells up to 0.8 m are reported.
    proj = DepthProjector(2).project(_kinect_frame([wall_x(0.525, -3.0, 3.0)]))
    assert proj.blind_bearings_rad.size > 0
    occ = OccupancyMap(SPEC)
    vis = compute_visibility(SPEC, proj, *occ.obstacle_hits(proj), VisibilityConfig())
    assert vis.flat_index.size == 0  # nothing valid: nothing seen
    x, y = SPEC.cell_to_world(*np.divmod(vis.blind_flat_index, SPEC.width_cells))
    r = np.hypot(x - 0.025, y - 0.025)
    assert r.max() <= 0.8 and r.max() > 0.7
    row, col = SPEC.world_to_cell(0.525, 0.025)
    assert int(row) * SPEC.width_cells + int(col) in set(vis.blind_flat_index.tolist())  # the wall's cell
    occ.integrate(vis)
    assert occ.occupied()[int(row), int(col)]  # a likely obstacle until seen from farther away
    # The same wall 2 m away is seen: no blind evidence, the floor before it is free.
    far = DepthProjector(2).project(_kinect_frame([wall_x(2.025, -3.0, 3.0)]))
    assert far.blind_bearings_rad.size == 0


def test_an_overhang_seen_from_afar_is_not_cleared_by_rays_passing_under_it_up_close() -> None:
    # A coffee table's top, 0.30-0.42 m up, its near edge at x = 0.5. From 2 m away the Kinect
    # (0.39 m up) sees the edge: occupied. From 0.475 m away the top is inside the 0.8 m minimum
    # range (no return: blind pixels), while rays to the floor 1.0-2.06 m away pass under it and
    # prove the band empty at their own heights. The edge stays occupied.
    top = Box(0.5, 1.1, -0.5, 0.5, 0.30, 0.42, "table")
    occ = OccupancyMap(SPEC)

    def look_from(x_m: float) -> Visibility:
        T = camera_pose(x_m, 0.025, 0.0, height_m=0.39)
        depth, _ = render([top], T, min_range_m=0.8)
        proj = DepthProjector(2).project(RgbdFrame(0.0, np.zeros((240, 320, 3), np.uint8), depth, KINECT_320, T,
                                                   0.8, 4.0))
        return compute_visibility(SPEC, proj, *occ.obstacle_hits(proj), VisibilityConfig())

    row, col = (int(v) for v in SPEC.world_to_cell(0.525, 0.025))
    edge = row * SPEC.width_cells + col
    far = look_from(-1.475)
    assert edge in set(far.hit_flat_index.tolist())
    occ.integrate(far)
    assert occ.occupied()[row, col]
    for _ in range(10):  # four seconds of frames up close
        near = look_from(0.025)
        assert edge in set(near.flat_index.tolist())  # the rays under the top do reach past it
        occ.integrate(near)
    assert occ.occupied()[row, col]
