"""The GT semantic camera on synthetic segmentation buffers (no simulator)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from finder.errors import ConfigError
from finder.types import CameraIntrinsics
from tests.finder.perception.frames import make_frame
from twin.sim.segmentation import instance_masks
from twin.sim.semantic_camera import SemanticCamera, SemanticCameraConfig

H, W = 60, 80
BODIES = {3: (10, "sofa"), 4: (11, "tv"), 5: (11, "tv"), 7: (12, "toilet")}


def _scene(depth_m: float = 2.0) -> tuple[np.ndarray, np.ndarray]:
    """sofa: 20x30 = 600 px; tv: two bodies, 10x10 + 10x10 = 200 px; toilet: 5x4 = 20 px."""
    ids = np.full((H, W), -1, dtype=np.int32)
    ids[0:20, 0:30] = 3
    ids[30:40, 40:50] = 4
    ids[40:50, 40:50] = 5
    ids[55:60, 70:74] = 7
    depth = np.where(ids >= 0, depth_m, 0.0).astype(np.float32)
    return ids, depth


def _intr() -> CameraIntrinsics:
    return CameraIntrinsics.from_fov(W, H, 1.0, 0.75)


def _binomial_ok(count: int, n: int, p: float) -> bool:
    return abs(count - n * p) <= 4.0 * math.sqrt(n * p * (1.0 - p)) + 1.0


def test_instance_masks_merge_bodies_of_one_instance() -> None:
    ids, _ = _scene()
    masks = instance_masks(ids, BODIES)
    assert list(masks) == [10, 11, 12]
    assert masks[11][0] == "tv" and masks[11][1].sum() == 200 and masks[10][1].sum() == 600


def test_perfect_preset_reports_every_visible_instance_exactly() -> None:
    ids, depth = _scene()
    cam = SemanticCamera(BODIES, np.random.default_rng(0), SemanticCameraConfig.perfect())
    dets = cam.detect(make_frame(depth, intr=_intr()), ids)
    assert [(d.label, d.score, d.box_xyxy_px) for d in dets] == [
        ("sofa", 1.0, (0, 0, 30, 20)),
        ("tv", 1.0, (40, 30, 50, 50)),
        ("toilet", 1.0, (70, 55, 74, 60)),
    ]
    np.testing.assert_array_equal(dets[1].mask, (ids == 4) | (ids == 5))


def test_detection_probability_formula_hand_computed() -> None:
    cfg = SemanticCameraConfig(
        detection_prob_near=0.9, detection_prob_far=0.5, near_distance_m=1.0, far_distance_m=5.0,
        min_pixels=100, full_pixels=500,
    )
    assert cfg.detection_probability(0.5, 1000) == pytest.approx(0.9)
    assert cfg.detection_probability(3.0, 1000) == pytest.approx(0.7)
    assert cfg.detection_probability(3.0, 300) == pytest.approx(0.35)
    assert cfg.detection_probability(9.0, 50) == 0.0


def test_miss_and_false_positive_rates_match_the_configuration() -> None:
    cfg = SemanticCameraConfig(
        detection_prob_near=0.9, detection_prob_far=0.5, near_distance_m=1.0, far_distance_m=5.0,
        min_pixels=100, full_pixels=500, false_positive_rate=0.2, confusion=(),
    )
    ids, depth = _scene(depth_m=3.0)  # p_distance = 0.7
    frame = make_frame(depth, intr=_intr())
    cam = SemanticCamera(BODIES, np.random.default_rng(42), cfg)
    n = 3000
    truth = {category: mask for category, mask in instance_masks(ids, BODIES).values()}
    counts = dict.fromkeys(truth, 0)
    fps = 0
    for _ in range(n):
        for d in cam.detect(frame, ids):
            if d.label in truth and np.array_equal(d.mask, truth[d.label]):
                counts[d.label] += 1
            else:  # a random box: never the shape of an instance mask here
                fps += 1
    assert _binomial_ok(counts["sofa"], n, 0.7)  # 600 px: p_pixels = 1
    assert _binomial_ok(counts["tv"], n, 0.7 * 0.25)  # 200 px: p_pixels = (200 - 100) / 400
    assert counts["toilet"] == 0  # 20 px: below min_pixels
    assert _binomial_ok(fps, n, 0.2)


def test_confusion_rate_matches_the_table() -> None:
    cfg = replace(SemanticCameraConfig.perfect(), confusion=(("sofa", "chair", 0.3),))
    ids, depth = _scene()
    cam = SemanticCamera({3: (10, "sofa")}, np.random.default_rng(7), cfg)
    frame = make_frame(depth, intr=_intr())
    n = 2000
    chairs = sum(cam.detect(frame, ids)[0].label == "chair" for _ in range(n))
    assert _binomial_ok(chairs, n, 0.3)


def test_scores_are_noisy_within_bounds_and_seeded() -> None:
    ids, depth = _scene(1.0)
    frame = make_frame(depth, intr=_intr())

    def run(seed: int) -> list[tuple[str, float]]:
        cam = SemanticCamera(BODIES, np.random.default_rng(seed), SemanticCameraConfig())
        return [(d.label, d.score) for _ in range(50) for d in cam.detect(frame, ids)]

    a, b, c = run(1), run(1), run(2)
    assert a == b and a != c
    scores = np.array([s for _, s in a])
    assert scores.min() >= 0.3 and scores.max() <= 1.0 and scores.std() > 0.02


def test_bad_input_is_a_clear_error() -> None:
    ids, depth = _scene()
    cam = SemanticCamera(BODIES, np.random.default_rng(0))
    with pytest.raises(ConfigError, match="body_ids shape"):
        cam.detect(make_frame(depth, intr=_intr()), ids[:10])
    with pytest.raises(ConfigError, match="false_positive_rate"):
        SemanticCameraConfig(false_positive_rate=1.5)
    with pytest.raises(ConfigError, match="sums above 1"):
        SemanticCameraConfig(confusion=(("sofa", "chair", 0.7), ("sofa", "bed", 0.6)))
