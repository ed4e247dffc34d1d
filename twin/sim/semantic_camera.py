"""The ground-truth semantic camera: detections from the segmentation buffer, with a seeded error model.

It is the fast default detector for sweeps and CI. Visible masks per object instance come from
the per-pixel body ids of a Kinect capture and a body id -> (instance id, category) map, walked by
:func:`twin.sim.segmentation.detect_instances`. Each visible instance is then detected with probability

    p = p_distance(d) * p_pixels(n)

where ``d`` is the median valid depth of its mask (``far_distance_m`` when it has none),
``p_distance`` falls linearly from ``detection_prob_near`` at ``near_distance_m`` to
``detection_prob_far`` at ``far_distance_m``, and ``p_pixels`` rises linearly from 0 at
``min_pixels`` to 1 at ``full_pixels``. A detected instance gets a score ~ N(score_mean,
score_std) clipped to [score_min, 1], and its label may be swapped through the confusion table.
Each frame also holds one false positive with probability ``false_positive_rate``: a random box
with a random label from ``false_positive_labels``. The camera reads only the segmentation, the
frame and the map it is given; everything random comes from the injected generator.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from finder.errors import ConfigError
from finder.perception.detector import mask_box
from finder.types import Detection, RgbdFrame
from twin.sim.segmentation import InstanceKey, SegmentationCamera

# A few plausible confusions of a real detector among household categories: (true, seen as, probability).
DEFAULT_CONFUSION: tuple[tuple[str, str, float], ...] = (
    ("sofa", "chair", 0.05),
    ("chair", "sofa", 0.03),
    ("armchair", "sofa", 0.10),
    ("tv", "laptop", 0.03),
    ("laptop", "tv", 0.05),
    ("table", "dining table", 0.10),
    ("coffee table", "table", 0.10),
    ("nightstand", "cabinet", 0.08),
    ("backpack", "handbag", 0.08),
    ("garbage bin", "vase", 0.05),
)
DEFAULT_FALSE_POSITIVE_LABELS: tuple[str, ...] = ("chair", "tv", "plant", "bottle", "cup", "book", "lamp")


@dataclass(frozen=True)
class SemanticCameraConfig:
    detection_prob_near: float = 0.95
    detection_prob_far: float = 0.6
    near_distance_m: float = 1.5
    far_distance_m: float = 5.0
    min_pixels: int = 40
    full_pixels: int = 1200
    score_mean: float = 0.75
    score_std: float = 0.1
    score_min: float = 0.3
    false_positive_rate: float = 0.05
    false_positive_labels: tuple[str, ...] = DEFAULT_FALSE_POSITIVE_LABELS
    false_positive_score_mean: float = 0.45
    confusion: tuple[tuple[str, str, float], ...] = DEFAULT_CONFUSION

    def __post_init__(self) -> None:
        probs = {
            "detection_prob_near": self.detection_prob_near,
            "detection_prob_far": self.detection_prob_far,
            "false_positive_rate": self.false_positive_rate,
        }
        for name, p in probs.items():
            if not 0.0 <= p <= 1.0:
                raise ConfigError(f"SemanticCameraConfig.{name} must be in [0, 1], got {p}")
        if not 0.0 <= self.near_distance_m < self.far_distance_m:
            raise ConfigError("SemanticCameraConfig: need 0 <= near_distance_m < far_distance_m")
        if not 0 <= self.min_pixels < self.full_pixels:
            raise ConfigError("SemanticCameraConfig: need 0 <= min_pixels < full_pixels")
        if self.score_std < 0.0 or not 0.0 <= self.score_min <= 1.0:
            raise ConfigError("SemanticCameraConfig: score_std >= 0 and score_min in [0, 1]")
        if self.false_positive_rate > 0.0 and not self.false_positive_labels:
            raise ConfigError("SemanticCameraConfig: false positives need false_positive_labels")
        for true, seen, p in self.confusion:
            if not 0.0 <= p <= 1.0 or true == seen:
                raise ConfigError(f"SemanticCameraConfig.confusion entry ({true}, {seen}, {p}) is invalid")
        for true in {t for t, _, _ in self.confusion}:
            if sum(p for t, _, p in self.confusion if t == true) > 1.0:
                raise ConfigError(f"SemanticCameraConfig.confusion of {true!r} sums above 1")

    @classmethod
    def perfect(cls) -> SemanticCameraConfig:
        """Every visible pixel of every instance detected, score 1, no false positives or confusion."""
        return cls(
            detection_prob_near=1.0, detection_prob_far=1.0, min_pixels=0, full_pixels=1,
            score_mean=1.0, score_std=0.0, score_min=1.0, false_positive_rate=0.0, confusion=(),
        )

    @classmethod
    def moderate(cls) -> SemanticCameraConfig:
        return cls()

    def detection_probability(self, distance_m: float, pixels: int) -> float:
        """p_distance(d) * p_pixels(n) of the module docstring."""
        t = np.clip((distance_m - self.near_distance_m) / (self.far_distance_m - self.near_distance_m), 0.0, 1.0)
        p_dist = self.detection_prob_near + t * (self.detection_prob_far - self.detection_prob_near)
        p_pix = np.clip((pixels - self.min_pixels) / (self.full_pixels - self.min_pixels), 0.0, 1.0)
        return float(p_dist * p_pix) if pixels > 0 else 0.0


class SemanticCamera(SegmentationCamera):
    """Ground-truth detections with the configured error model (see the module docstring)."""

    def __init__(
        self,
        body_to_object: Mapping[int, tuple[InstanceKey, str]],
        rng: np.random.Generator,
        config: SemanticCameraConfig | None = None,
    ) -> None:
        self.config = config or SemanticCameraConfig()
        super().__init__(body_to_object, SemanticErrors(self.config, rng))


class SemanticErrors:
    """The error model of the module docstring, drawn from ``rng``: the semantic camera's
    :class:`~twin.sim.segmentation.InstanceErrors`."""

    def __init__(self, config: SemanticCameraConfig, rng: np.random.Generator) -> None:
        self.config = config
        self._rng = rng

    def report(
        self, frame: RgbdFrame, instance: InstanceKey, category: str, mask: NDArray[np.bool_]
    ) -> Detection | None:
        pixels = int(mask.sum())
        p = self.config.detection_probability(self._distance_m(frame, mask), pixels)
        draw = self._rng.random()  # always drawn: the stream does not depend on earlier outcomes' branches
        box = mask_box(mask)
        if draw >= p or box is None:  # instance_masks gives no empty mask
            return None
        return Detection(self._confuse(category), self._score(self.config.score_mean), box, mask)

    def false_positives(self, shape: tuple[int, ...]) -> list[Detection]:
        """At most one: with probability ``false_positive_rate``, a random box with a random label."""
        cfg = self.config
        if cfg.false_positive_rate <= 0.0 or self._rng.random() >= cfg.false_positive_rate:
            return []
        h, w = int(shape[0]), int(shape[1])
        bw = int(self._rng.integers(max(w // 16, 1), max(w // 4, 2)))
        bh = int(self._rng.integers(max(h // 16, 1), max(h // 4, 2)))
        u0 = int(self._rng.integers(0, w - bw + 1))
        v0 = int(self._rng.integers(0, h - bh + 1))
        mask = np.zeros((h, w), dtype=bool)
        mask[v0 : v0 + bh, u0 : u0 + bw] = True
        label = cfg.false_positive_labels[int(self._rng.integers(len(cfg.false_positive_labels)))]
        return [Detection(label, self._score(cfg.false_positive_score_mean), (u0, v0, u0 + bw, v0 + bh), mask)]

    def _distance_m(self, frame: RgbdFrame, mask: NDArray[np.bool_]) -> float:
        d = frame.depth_m[mask]
        d = d[np.isfinite(d) & (d > 0.0)]
        return float(np.median(d)) if d.size else self.config.far_distance_m

    def _score(self, mean: float) -> float:
        cfg = self.config
        return float(np.clip(mean + cfg.score_std * self._rng.standard_normal(), cfg.score_min, 1.0))

    def _confuse(self, category: str) -> str:
        options = [(seen, p) for true, seen, p in self.config.confusion if true == category]
        if not options:
            return category
        u = self._rng.random()
        acc = 0.0
        for seen, p in options:
            acc += p
            if u < acc:
                return seen
        return category
