"""The simulated Kinect: depth accuracy, validity, noise statistics, back-projection, FOV."""

from __future__ import annotations

import math

import numpy as np
import pytest

from finder.geometry import R_BODY_OPTICAL, make_transform, transform_points
from finder.types import CameraIntrinsics
from twin.sim.kinect import (
    Kinect,
    KinectCapture,
    KinectConfig,
    _rounded_normal_table,
    axial_sigma_m,
    quantize_disparity,
)
from twin.sim.scenery import add_box
from twin.sim.sim_config import SimConfig
from twin.sim.simulation import Simulation

pytestmark = pytest.mark.sim

CAMERA_Z_M = 0.3
# Optical frame of a camera at (0, 0, 0.3) looking along world +x.
T_WORLD_CAMERA = make_transform(R_BODY_OPTICAL, (0.0, 0.0, CAMERA_Z_M))


def wall_capture(distance_m: float, config: KinectConfig, seed: int = 0, renderer: str = "tiny") -> KinectCapture:
    with Simulation(SimConfig(renderer=renderer)) as sim:  # type: ignore[arg-type]
        add_box(sim, (distance_m + 0.05, 0.0, 1.5), (0.05, 10.0, 3.0))  # face at x = distance_m
        return Kinect(sim, config, np.random.default_rng(seed)).capture(T_WORLD_CAMERA, 0.0)


def test_intrinsics_from_the_kinect_fov() -> None:
    K = KinectConfig().intrinsics
    assert K.fx_px == pytest.approx(320.0 / math.tan(math.radians(28.5)))
    assert K.fy_px == pytest.approx(240.0 / math.tan(math.radians(21.5)))
    small = KinectConfig(width_px=160, height_px=120).intrinsics
    assert small.fx_px == pytest.approx(K.fx_px / 4.0)
    assert (small.hfov_rad, small.vfov_rad) == pytest.approx((K.hfov_rad, K.vfov_rad))


@pytest.mark.parametrize("distance_m", [1.0, 2.0, 3.5])
def test_noise_free_wall_reads_its_distance(distance_m: float) -> None:
    depth = wall_capture(distance_m, KinectConfig().noiseless()).frame.depth_m
    assert np.all(depth > 0.0)
    assert np.max(np.abs(depth - distance_m)) < 1e-3


@pytest.mark.parametrize("distance_m", [1.0, 2.0, 3.5])
def test_noisy_wall_is_within_the_noise_model(distance_m: float) -> None:
    config = KinectConfig(quantize_disparity=False)
    depth = wall_capture(distance_m, config, seed=1).frame.depth_m.astype(np.float64)
    sigma = float(axial_sigma_m(np.array(distance_m)))
    error = depth[depth > 0] - distance_m
    assert np.mean(np.abs(error) > 4.0 * sigma) < 1e-3  # Gaussian: 6e-5 of the pixels
    assert np.std(error) == pytest.approx(sigma, rel=0.05)
    assert abs(np.mean(error)) < 0.1 * sigma


def test_disparity_quantisation_steps() -> None:
    z = np.array([1.0, 1.0005, 4.0], dtype=np.float32)
    q = quantize_disparity(z)
    assert q[0] == q[1]  # 0.5 mm apart: the same 11-bit level at 1 m (steps of ~3 mm)
    assert abs(float(q[2]) - 4.0) < 0.03  # ~5 cm steps at 4 m: within half a step
    assert quantize_disparity(np.zeros(2, dtype=np.float32)).tolist() == [0.0, 0.0]


@pytest.mark.parametrize(("distance_m", "near_mode"), [(4.5, False), (0.6, False), (3.3, True), (0.3, True)])
def test_out_of_range_is_invalid(distance_m: float, near_mode: bool) -> None:
    config = KinectConfig(near_mode=near_mode).noiseless()
    frame = wall_capture(distance_m, config).frame
    assert not frame.valid_depth.any()
    assert frame.min_range_m == (0.4 if near_mode else 0.8)


def test_no_return_is_invalid() -> None:
    with Simulation(SimConfig(renderer="tiny")) as sim:
        capture = Kinect(sim, KinectConfig(), np.random.default_rng(0)).capture(T_WORLD_CAMERA, 0.0)
    assert not capture.frame.valid_depth.any()
    assert np.all(capture.body_ids == -1)


def test_back_projection_lands_on_the_true_point() -> None:
    # A thin plate off the optical axis: the camera sees (almost) only its front face x = 1.999.
    center = np.array([2.0, 0.4, 0.5])
    with Simulation(SimConfig(renderer="tiny")) as sim:
        plate = add_box(sim, (2.0, 0.4, 0.5), (0.001, 0.1, 0.1))
        capture = Kinect(sim, KinectConfig().noiseless(), np.random.default_rng(0)).capture(T_WORLD_CAMERA, 0.0)
    v, u = np.nonzero(capture.body_ids == plate)
    assert len(u) > 500
    frame = capture.frame
    points = transform_points(frame.T_world_camera, frame.intrinsics.backproject(u, v, frame.depth_m[v, u]))
    assert np.max(np.abs(points[:, 0] - 1.999)) < 0.01
    assert np.all(np.abs(points[:, 1:] - center[1:]) < 0.1 + 0.01)
    assert np.mean(points, axis=0) == pytest.approx([1.999, center[1], center[2]], abs=0.01)


def measured_fov_deg(axis: str) -> float:
    """Thin poles at 0.25 deg steps 3 m away; the FOV is the span of the poles the image shows."""
    angles = np.radians(np.arange(-40.0, 40.0 + 1e-9, 0.25))
    with Simulation(SimConfig(renderer="tiny")) as sim:
        bodies = {}
        for a in angles:
            if axis == "h":
                center = (3.0 * math.cos(a), 3.0 * math.sin(a), CAMERA_Z_M)
                half = (0.002, 0.002, 0.3)
            else:
                center = (3.0 * math.cos(a), 0.0, CAMERA_Z_M + 3.0 * math.sin(a))
                half = (0.002, 0.3, 0.002)
            bodies[add_box(sim, center, half, yaw_rad=a if axis == "h" else 0.0)] = a
        capture = Kinect(sim, KinectConfig(segmentation=True), np.random.default_rng(0)).capture(T_WORLD_CAMERA, 0.0)
    seen = [bodies[b] for b in np.unique(capture.body_ids) if b in bodies]
    return math.degrees(max(seen) - min(seen))


def test_field_of_view_measured_from_the_image() -> None:
    assert measured_fov_deg("h") == pytest.approx(57.0, abs=0.6)
    assert measured_fov_deg("v") == pytest.approx(43.0, abs=0.6)


def test_same_seed_same_frame() -> None:
    a = wall_capture(2.0, KinectConfig(), seed=7).frame.depth_m
    b = wall_capture(2.0, KinectConfig(), seed=7).frame.depth_m
    c = wall_capture(2.0, KinectConfig(), seed=8).frame.depth_m
    assert np.array_equal(a, b) and not np.array_equal(a, c)


def test_both_renderers_agree_on_depth() -> None:
    tiny = wall_capture(2.0, KinectConfig(width_px=160, height_px=120).noiseless(), renderer="tiny")
    auto = wall_capture(2.0, KinectConfig(width_px=160, height_px=120).noiseless(), renderer="auto")
    assert np.max(np.abs(tiny.frame.depth_m - auto.frame.depth_m)) < 2e-3
    assert (
        tiny.frame.intrinsics
        == auto.frame.intrinsics
        == CameraIntrinsics.from_fov(160, 120, math.radians(57), math.radians(43))
    )


@pytest.mark.parametrize("sigma_px", [0.5, 0.8, 1.5])
def test_lateral_jitter_offsets_follow_a_rounded_normal_to_the_nearest_256th(sigma_px: float) -> None:
    table = _rounded_normal_table(sigma_px)
    assert table.shape == (256,)
    scale = sigma_px * math.sqrt(2.0)
    for k in range(-6, 7):
        p = 0.5 * (math.erf((k + 0.5) / scale) - math.erf((k - 0.5) / scale))  # P(round(N(0, sigma)) = k)
        assert abs(np.count_nonzero(table == k) / 256.0 - p) <= 1.0 / 256.0
    assert not _rounded_normal_table(0.0).any()
