"""Closest-point target waypoints (paper IV-A) and the instance tracker."""

from __future__ import annotations

import math

import numpy as np
import pytest

from finder.errors import ConfigError
from finder.geometry import transform_points
from finder.perception.tracking import TargetTracker, TrackerConfig
from finder.perception.waypoints import (
    TargetWaypoint,
    WaypointConfig,
    closest_point_waypoint,
    nearer_than_depth,
    supported,
)
from finder.types import RgbdFrame

from .frames import INTR, camera_pose, detection, make_frame, sphere_depth

CENTRE = (0.2, 0.1, 2.0)  # optical frame, metres
RADIUS = 0.3


def _true_closest_world(T: np.ndarray) -> np.ndarray:
    c = np.array(CENTRE)
    closest = c - RADIUS * c / np.linalg.norm(c)
    return transform_points(T, closest[None, :])[0]


def test_waypoint_is_the_true_closest_surface_point_in_a_noise_free_frame() -> None:
    T = camera_pose(1.0, 2.0, 0.3, math.pi / 2)
    depth = sphere_depth(CENTRE, RADIUS)
    wp = closest_point_waypoint(make_frame(depth, T), detection("toilet", depth > 0))
    assert wp is not None
    assert np.linalg.norm(wp.point_world - _true_closest_world(T)) < 0.05
    assert wp.range_m == pytest.approx(np.linalg.norm(CENTRE) - RADIUS, abs=0.02)
    assert wp.label == "toilet" and wp.score == 0.9


def test_isolated_near_outliers_and_noise_are_rejected() -> None:
    T = camera_pose()
    depth = sphere_depth(CENTRE, RADIUS)
    mask = depth > 0
    rng = np.random.default_rng(3)
    noisy = np.where(mask, depth + rng.normal(0.0, 0.01, depth.shape), 0.0).astype(np.float32)
    v, u = np.nonzero(mask)
    picks = rng.choice(v.size, size=4, replace=False)
    noisy[v[picks], u[picks]] = 0.6  # flying pixels well in front of the object
    frame = make_frame(noisy, T)
    wp = closest_point_waypoint(frame, detection("toilet", mask))
    assert wp is not None and np.linalg.norm(wp.point_world - _true_closest_world(T)) < 0.05
    naive = closest_point_waypoint(
        frame, detection("toilet", mask), WaypointConfig(min_support_px=1, closest_percentile=0, max_gap_m=0.0)
    )
    assert naive is not None and naive.range_m < 0.7  # without rejection the outlier wins


def test_an_occluders_band_inside_the_mask_is_not_the_waypoint() -> None:
    """Mask and depth disagree at an occluding edge: a row of mask pixels (each well supported) carries a
    nearer surface's 1.0 m; the object's own closest point is still the waypoint."""
    T = camera_pose()
    depth = sphere_depth(CENTRE, RADIUS)
    mask = depth > 0
    v, u = np.nonzero(mask)
    band = v == int(np.median(v))  # one image row through the middle of the mask
    occluded = depth.copy()
    occluded[v[band], u[band]] = 1.0
    assert band.sum() >= 10
    frame = make_frame(occluded, T)
    wp = closest_point_waypoint(frame, detection("toilet", mask))
    assert wp is not None and np.linalg.norm(wp.point_world - _true_closest_world(T)) < 0.05
    naive = closest_point_waypoint(frame, detection("toilet", mask), WaypointConfig(max_gap_m=0.0))
    assert naive is not None and naive.range_m == pytest.approx(1.0, abs=0.03)  # z 1.0 m: the band wins unsplit


def test_a_sliver_of_valid_depth_makes_no_waypoint() -> None:
    depth = np.zeros((120, 160), dtype=np.float32)  # beyond range: no valid depth...
    depth[50:55, 70:75] = 2.0  # ...but for 25 px < 0.15% of 19200 = 28.8 px
    mask = np.zeros(depth.shape, dtype=bool)
    mask[40:80, 60:100] = True  # a large mask
    frame = make_frame(depth, camera_pose())
    no_erosion = WaypointConfig(erosion_px=0)
    assert closest_point_waypoint(frame, detection("sofa", mask), no_erosion) is None
    depth[55, 70:75] = 2.0  # 30 px
    assert closest_point_waypoint(make_frame(depth, camera_pose()), detection("sofa", mask), no_erosion) is not None


def test_the_sliver_floor_counts_valid_depth_before_erosion() -> None:
    """At 640 x 480 the floor is 461 px: a 200 px tall object of width 2 (400 px) makes no waypoint,
    widths 3 and 5 (600, 1000 px) do, with the default 2 px erosion."""
    from finder.types import CameraIntrinsics, RgbdFrame

    intr = CameraIntrinsics.from_fov(640, 480, math.radians(57.0), math.radians(43.0))
    for width, expected in ((2, False), (3, True), (5, True)):
        depth = np.full((480, 640), 2.0, dtype=np.float32)
        mask = np.zeros(depth.shape, dtype=bool)
        mask[100:300, 300 : 300 + width] = True
        frame = RgbdFrame(0.0, np.zeros((480, 640, 3), np.uint8), depth, intr, camera_pose(), 0.4, 4.0)
        assert (closest_point_waypoint(frame, detection("tv", mask)) is not None) is expected, width


def test_largest_range_group_by_hand() -> None:
    from finder.perception.waypoints import largest_range_group

    ranges = np.array([1.0, 3.1, 1.05, 3.0, 3.2, 9.0])
    assert sorted(largest_range_group(ranges, np.arange(6), 0.25).tolist()) == [1, 3, 4]
    assert sorted(largest_range_group(ranges, np.array([0, 2, 5]), 0.25).tolist()) == [0, 2]


def test_no_valid_depth_gives_no_waypoint_and_bad_mask_is_an_error() -> None:
    depth = np.zeros((120, 160), dtype=np.float32)
    mask = np.zeros((120, 160), dtype=bool)
    mask[10:20, 10:20] = True
    assert closest_point_waypoint(make_frame(depth), detection("tv", mask)) is None
    with pytest.raises(ConfigError):
        closest_point_waypoint(make_frame(depth), detection("tv", np.ones((5, 5), dtype=bool)))


def test_supported_counts_neighbours_within_the_window() -> None:
    r = np.array([1.0, 2.0, 2.01, 2.02, 5.0])
    np.testing.assert_array_equal(supported(r, 0.05, 3), [False, True, True, True, False])


def _wp(label: str, x: float, y: float, t: float, score: float = 0.8) -> TargetWaypoint:
    return TargetWaypoint(label, score, np.array([x, y, 0.5]), 2.0, (0, 0), t)


def test_tracker_merges_by_distance_and_smooths_the_goal() -> None:
    tracker = TargetTracker(TrackerConfig(merge_distance_m=1.0, smoothing=0.5, min_observations=2))
    first = tracker.update([_wp("tv", 1.0, 0.0, 0.0), _wp("tv", 5.0, 0.0, 0.0), _wp("bed", 1.2, 0.0, 0.0)])
    assert [t.track_id for t in first] == [0, 1, 2] and not any(t.confirmed for t in first)
    second = tracker.update([_wp("tv", 1.4, 0.0, 1.0, score=0.9)])
    assert len(second) == 1 and second[0].track_id == 0
    np.testing.assert_allclose(second[0].goal_world, [1.2, 0.0, 0.5])  # 0.5 * 1.0 + 0.5 * 1.4
    assert second[0].confirmed and second[0].n_observations == 2 and second[0].best_score == 0.9
    assert tracker.nearest("tv", 0.0, 0.0) is second[0]
    assert tracker.nearest("bed", 0.0, 0.0) is None  # seen once: not confirmed
    third = tracker.update([_wp("tv", 3.0, 0.0, 2.0)])  # 1.8 m from track 0, 2 m from track 1
    assert third[0].track_id == 3
    tracker.forget("tv")
    assert [t.label for t in tracker.tracks()] == ["bed"]
    assert tracker.update([_wp("tv", 1.0, 0.0, 3.0)])[0].track_id == 4  # ids are never reused


def test_tracker_gives_each_track_at_most_one_waypoint_per_frame() -> None:
    tracker = TargetTracker(TrackerConfig(merge_distance_m=1.0, smoothing=1.0, min_observations=1))
    tracker.update([_wp("chair", 0.0, 0.0, 0.0)])
    out = tracker.update([_wp("chair", 0.5, 0.0, 1.0), _wp("chair", 0.2, 0.0, 1.0)])
    assert [(t.track_id, float(t.goal_world[0])) for t in out] == [(0, 0.2), (1, 0.5)]


def _kinect_frame(depth: np.ndarray, height_m: float = 0.5) -> RgbdFrame:
    """160 x 120, level at ``height_m`` facing +x, the Kinect's 0.8-4 m range."""
    return RgbdFrame(0.0, np.zeros((120, 160, 3), np.uint8), depth.astype(np.float32), INTR, camera_pose(z_m=height_m),
                     0.8, 4.0)


def _floor_depth(height_m: float = 0.5) -> np.ndarray:
    """The z-depth at which each pixel's ray meets the floor (0 above the horizon)."""
    v = np.arange(120, dtype=np.float64)[:, None] * np.ones((1, 160))
    down = (v - INTR.cy_px) / INTR.fy_px  # per unit of z-depth, for a level camera
    with np.errstate(divide="ignore"):
        return np.where(down > 0.0, height_m / down, 0.0)


def test_an_object_nearer_than_the_range_is_bounded_by_the_floor_its_lower_rays_would_meet() -> None:
    """A box from row 20 to the bottom, columns 60-99, with no depth; the floor around it is measured.
    Rows from 84 down meet the floor within 3.2 m, 0.8 of the range ((v - 59.5) / fy >= 0.5 / 3.2 with
    fy = 152.4), so the object is nearer than 0.8 m z-depth along them; the nearest such point lies
    0.8 m ahead, by the axis (half a pixel off it: the image has no centre column)."""
    floor = _floor_depth()
    depth = np.where((floor >= 0.8) & (floor <= 4.0), floor, 0.0)
    mask = np.zeros((120, 160), dtype=bool)
    mask[20:, 60:100] = True
    depth[mask] = 0.0
    bound = nearer_than_depth(_kinect_frame(depth), detection("plant", mask))
    assert bound is not None
    assert bound[0] == pytest.approx(0.8, abs=1e-9) and abs(bound[1]) < 0.8 * 0.5 / INTR.fx_px + 1e-9
    assert closest_point_waypoint(_kinect_frame(depth), detection("plant", mask)) is None


def test_no_bound_when_the_object_is_measured_far_or_only_seen_above_the_horizon() -> None:
    floor = _floor_depth()
    mask = np.zeros((120, 160), dtype=bool)
    mask[20:, 60:100] = True
    measured = np.where(mask, 2.0, 0.0)  # the object at 2 m: it has depth
    assert nearer_than_depth(_kinect_frame(measured), detection("plant", mask)) is None
    # A loose mask over a far object: its lower rows show the floor at a measured depth.
    spilled = np.where(mask & (floor >= 0.8) & (floor <= 4.0), floor, 0.0)
    assert nearer_than_depth(_kinect_frame(spilled), detection("plant", mask)) is None
    # Above the horizon no ray meets the floor within range: too near and too far look alike.
    high = np.zeros((120, 160), dtype=bool)
    high[10:60, 60:100] = True
    assert nearer_than_depth(_kinect_frame(np.zeros((120, 160))), detection("tv", high)) is None
    # Rows 76-82 meet the floor 3.3-4.6 m away: a camera pitched a quarter degree up sees no floor there
    # (beyond 4 m) and reports none, which is not an object standing near.
    far_end = np.zeros((120, 160), dtype=bool)
    far_end[76:83, 60:100] = True
    assert nearer_than_depth(_kinect_frame(np.zeros((120, 160))), detection("tv", far_end)) is None
    assert nearer_than_depth(_kinect_frame(np.zeros((120, 160))), detection("tv", far_end),
                             WaypointConfig(blind_floor_within=1.0)) is not None
    with pytest.raises(ConfigError):
        WaypointConfig(blind_share=0.0)
