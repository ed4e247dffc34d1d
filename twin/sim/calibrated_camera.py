"""The calibrated semantic camera: detections from the segmentation, drawn from a model fitted to a real detector.

Like :class:`~twin.sim.semantic_camera.SemanticCamera` it reads the per-pixel body ids of a capture
and a body id -> (instance, category) map (walked by :func:`twin.sim.segmentation.detect_instances`),
but its error model is measured: a :class:`~twin.sim.calibrated_model.CalibratedDetectorModel`, whose
docstring gives the equations, read from ``twin/sim/detector_models/`` by
:mod:`twin.sim.calibrated_model_loader`.

A visible instance's features are its area fraction (visible pixels / image pixels), the median of its
valid depths (NaN when none is valid) and whether the box of its mask touches the image's border. It is
reported as itself with the model's detection probability, else as a label of the category's confusion
distribution with the confusion probability, else missed; a reported instance's box is the box of its
visible mask and its mask that mask. Background false positives follow, boxes of the model's sizes
placed uniformly in the image.

The draws per instance are four uniforms (detect, confuse, label, score) and per false positive four
uniforms and two normals, whatever the outcomes: given its generator the camera is deterministic, and
the stream does not depend on which branch an earlier draw took.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
from numpy.typing import NDArray

from finder.perception.detector import mask_box
from finder.types import Detection, RgbdFrame
from twin.sim.calibrated_model import CalibratedDetectorModel, pick_label, touches_border
from twin.sim.calibrated_model_loader import load_detector_model
from twin.sim.segmentation import InstanceKey, SegmentationCamera


def _normal_cdf(x: float) -> float:
    return 0.5 * (1.0 + math.erf(x / math.sqrt(2.0)))


class CalibratedCamera(SegmentationCamera):
    """Detections of the segmentation drawn from a :class:`CalibratedDetectorModel` (see the module docstring)."""

    def __init__(
        self,
        body_to_object: Mapping[int, tuple[InstanceKey, str]],
        rng: np.random.Generator,
        model: CalibratedDetectorModel | None = None,
        instance_assets: Mapping[str, str] | None = None,
    ) -> None:
        """``instance_assets``: instance id -> the asset id of its furniture model (``PlacedObject.asset_id``),
        for the model's per-asset terms; None, or an instance it does not name: its category's curves."""
        self.model = model if model is not None else load_detector_model()
        super().__init__(body_to_object, CalibratedErrors(self.model, rng, instance_assets))


class CalibratedErrors:
    """The draws of the module docstring from a model: the calibrated camera's
    :class:`~twin.sim.segmentation.InstanceErrors`."""

    def __init__(
        self, model: CalibratedDetectorModel, rng: np.random.Generator, instance_assets: Mapping[str, str] | None
    ) -> None:
        self.model = model
        self._instance_assets = dict(instance_assets) if instance_assets is not None else {}
        self._rng = rng

    def report(
        self, frame: RgbdFrame, instance: InstanceKey, category: str, mask: NDArray[np.bool_]
    ) -> Detection | None:
        model = self.model
        asset = self._instance_assets.get(str(instance))
        u_detect, u_confuse, u_label, u_score = (float(u) for u in self._rng.random(4))
        area = float(np.count_nonzero(mask)) / mask.size
        depths = frame.depth_m[mask]
        valid = depths[np.isfinite(depths) & (depths > 0.0)]
        distance = float(np.median(valid)) if valid.size else math.nan
        box = mask_box(mask)
        if box is None:  # instance_masks gives no empty mask
            return None
        border = touches_border(box, mask.shape[1], mask.shape[0])
        if u_detect < model.detection_probability(category, area, distance, border, asset):
            return Detection(category, model.quantile_at(model.correct_score_table(category), u_score), box, mask)
        if u_confuse < model.confusion_probability(category, area, distance, border, asset):
            label = pick_label(model.confusion_labels(category), u_label)
            return Detection(label, model.quantile_at(model.confused_scores, u_score), box, mask)
        return None

    def false_positives(self, shape: tuple[int, ...]) -> list[Detection]:
        model = self.model
        fp = model.false_positives
        if fp.mean_per_frame <= 0.0:
            return []
        h, w = int(shape[0]), int(shape[1])
        out = []
        r = fp.size_copula_correlation
        for _ in range(int(self._rng.poisson(fp.mean_per_frame))):
            u_label, u_score, u_col, u_row = (float(u) for u in self._rng.random(4))
            x, y = (float(v) for v in self._rng.standard_normal(2))
            y = r * x + math.sqrt(max(1.0 - r * r, 0.0)) * y
            bw = min(max(round(model.quantile_at(fp.width_fraction_quantiles, _normal_cdf(x)) * w), 1), w)
            bh = min(max(round(model.quantile_at(fp.height_fraction_quantiles, _normal_cdf(y)) * h), 1), h)
            u0 = min(int(u_col * (w - bw + 1)), w - bw)
            v0 = min(int(u_row * (h - bh + 1)), h - bh)
            mask = np.zeros((h, w), dtype=bool)
            mask[v0 : v0 + bh, u0 : u0 + bw] = True
            label = pick_label(fp.labels, u_label)
            score = model.quantile_at(model.false_positive_scores, u_score)
            out.append(Detection(label, score, (u0, v0, u0 + bw, v0 + bh), mask))
        return out
