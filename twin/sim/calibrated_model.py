"""The calibrated detector model: a real detector's errors as probabilities of a visible instance's features.

:class:`~twin.sim.calibrated_camera.CalibratedCamera` draws its detections from it. A
:class:`CalibratedDetectorModel` is fitted by ``benchmarks/fit_detector_model.py`` to judged frames of
the real detector (``benchmarks/bench_detection.py``) and shipped as JSON in ``twin/sim/detector_models/``
(read by :mod:`twin.sim.calibrated_model_loader`). It describes the detector at one score threshold ``s0``.

Features of a visible instance: its area fraction ``a`` (visible pixels / image pixels) and the median
``d`` of its valid depths (none when no pixel of it has a valid depth), put on the model's scale as

    z  = ln(max(a, a_min)) - z0
    dd = clip(d, d_lo, d_hi) - d0,  m = 0      (when some depth is valid)
    dd = 0,                         m = 1      (when none is)
    t  = 1 when the box of its visible mask touches the image's border (the object is cut off), else 0

**Detection.** An instance of category ``c`` and furniture model (asset) ``k`` is reported with its own
label (a match at score >= s0) with probability

    logit p_c = A_c + a_k + B_c z + C z^2 + G_c dd + M m + T t

where ``A_c, B_c, G_c`` are the category's coefficients (the shared ``A, B, G`` for a detector label
the fit never saw in view), ``C, M, T`` are shared and ``a_k`` is the asset's deviation from its
category (the detector finds some models of a category far more often than others; partially pooled by a
prior ``a_k ~ N(0, tau_asset^2)``). An asset the fit never saw, or an instance whose asset the camera is
not told, has ``a_k = 0``: its category's curve. A category that is not one of the detector's labels is
never reported as itself: ``p_c = 0``.

**Confusion.** An instance not reported as itself is reported as another label with probability

    logit q_c = A'_c + a'_k + B' z + C' z^2 + G' dd + M' m + T' t

(``a'_k`` the asset's confusion deviation, 0 for an unknown asset), the label drawn from the category's
distribution ``pi_c(l)``; a category the fit never saw confused has ``q_c = 0``. Otherwise the instance
is missed. A reported instance's box is the box of its visible mask and its mask that mask.

**Scores.** A score is drawn by the inverse of an empirical CDF given as a quantile table (levels
``0 = u_0 < ... < u_K = 1``, values linear in between): per category for correct reports (the
pooled table for a category without one), one table for confusions, one for false positives.

**False positives** on background: ``N ~ Poisson(lambda)`` per frame, each with a label from
``pi_FP``, a box of width and height fractions ``(Q_w(Phi(x)), Q_h(Phi(y)))`` where ``(x, y)`` are
standard normals of correlation ``r`` (a Gaussian copula of the two quantile tables), placed uniformly
in the image; its mask is its box.

"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np


def _sigmoid(x: float) -> float:
    if x >= 0.0:
        return 1.0 / (1.0 + math.exp(-x))
    e = math.exp(x)
    return e / (1.0 + e)


@dataclass(frozen=True)
class SharedTerms:
    """The shared coefficients of a logit ``A + B z + C z^2 + G dd + M m + T t`` (see the module docstring)."""

    intercept: float
    log_area: float
    log_area_sq: float
    distance: float
    no_depth: float
    border: float


@dataclass(frozen=True)
class CategoryTerms:
    """One category's detection coefficients ``A_c, B_c, G_c`` and the counts they were fitted on."""

    intercept: float
    log_area: float
    distance: float
    instances: int = 0
    detected: int = 0


@dataclass(frozen=True)
class ConfusionTerms:
    """One category's confusion intercept ``A'_c`` and label distribution ``pi_c``."""

    intercept: float
    labels: tuple[tuple[str, float], ...]
    instances: int = 0
    confused: int = 0


@dataclass(frozen=True)
class AssetTerms:
    """One furniture model's deviations ``a_k`` (detection) and ``a'_k`` (confusion) from its category's logits,
    and the counts of its instances in view they were fitted on."""

    category: str
    detection: float
    confusion: float
    instances: int = 0
    detected: int = 0
    confused: int = 0


@dataclass(frozen=True)
class FalsePositiveModel:
    """Background false positives per frame (see the module docstring)."""

    mean_per_frame: float
    labels: tuple[tuple[str, float], ...]
    width_fraction_quantiles: tuple[float, ...]
    height_fraction_quantiles: tuple[float, ...]
    size_copula_correlation: float


@dataclass(frozen=True)
class Rendering:
    """The rendering settings of the frames a model was fitted on."""

    width_px: int
    height_px: int
    renderer: str
    lighting: str  # as the fit recorded it ("default": PyBullet's light)
    asset_converter: str  # worlds.assets.manifest.CONVERTER_VERSION of the furniture's meshes and textures


@dataclass(frozen=True)
class CalibratedDetectorModel:
    """A real detector's behaviour at one score threshold, as fitted from judged frames (module docstring)."""

    detector: str
    score_threshold: float
    labels: frozenset[str]  # the vocabulary labels the detector reports
    log_area_center: float  # z0
    log_area_min: float  # ln(a_min)
    distance_center_m: float  # d0
    distance_min_m: float  # d_lo
    distance_max_m: float  # d_hi
    detection_shared: SharedTerms
    detection_categories: Mapping[str, CategoryTerms]
    confusion_shared: SharedTerms
    confusion_categories: Mapping[str, ConfusionTerms]
    quantile_levels: tuple[float, ...]
    pooled_correct_scores: tuple[float, ...]
    correct_scores: Mapping[str, tuple[float, ...]]
    confused_scores: tuple[float, ...]
    false_positive_scores: tuple[float, ...]
    false_positives: FalsePositiveModel
    rendering: Rendering
    fitted_world_seeds: tuple[int, ...]
    fitted_frames: int
    fitted_instances: int
    # asset id -> a_k, a'_k (the file's optional ``assets`` section); none: the category curves only
    assets: Mapping[str, AssetTerms] = field(default_factory=lambda: MappingProxyType({}))

    def features(self, area_fraction: float, distance_m: float) -> tuple[float, float, float]:
        """(z, dd, m) of the module docstring; ``distance_m`` NaN when no depth of the instance is valid."""
        z = math.log(max(area_fraction, math.exp(self.log_area_min))) - self.log_area_center
        if math.isnan(distance_m):
            return z, 0.0, 1.0
        d = min(max(distance_m, self.distance_min_m), self.distance_max_m)
        return z, d - self.distance_center_m, 0.0

    def asset_terms(self, category: str, asset: str | None) -> AssetTerms | None:
        """The fitted terms of an instance's asset; None (its category's curves) for no asset, an asset the fit
        never saw, or one it saw as another category."""
        own = self.assets.get(asset) if asset is not None else None
        return own if own is not None and own.category == category else None

    def detection_probability(
        self, category: str, area_fraction: float, distance_m: float, at_border: bool = False,
        asset: str | None = None,
    ) -> float:
        """``p_c``: the probability an instance (of furniture model ``asset``, when known) is reported with its
        own label at score >= the threshold."""
        if category not in self.labels or area_fraction <= 0.0:
            return 0.0
        s = self.detection_shared
        own = self.detection_categories.get(category)
        a, b, g = (own.intercept, own.log_area, own.distance) if own else (s.intercept, s.log_area, s.distance)
        terms = self.asset_terms(category, asset)
        a += terms.detection if terms is not None else 0.0
        z, dd, m = self.features(area_fraction, distance_m)
        return _sigmoid(a + b * z + s.log_area_sq * z * z + g * dd + s.no_depth * m + s.border * at_border)

    def confusion_probability(
        self, category: str, area_fraction: float, distance_m: float, at_border: bool = False,
        asset: str | None = None,
    ) -> float:
        """``q_c``: the probability an instance not reported as itself is reported as another label."""
        own = self.confusion_categories.get(category)
        if own is None or area_fraction <= 0.0:
            return 0.0
        s = self.confusion_shared
        terms = self.asset_terms(category, asset)
        a = own.intercept + (terms.confusion if terms is not None else 0.0)
        z, dd, m = self.features(area_fraction, distance_m)
        logit = a + s.log_area * z + s.log_area_sq * z * z + s.distance * dd + s.no_depth * m
        return _sigmoid(logit + s.border * at_border)

    def confusion_labels(self, category: str) -> tuple[tuple[str, float], ...]:
        own = self.confusion_categories.get(category)
        return own.labels if own else ()

    def correct_score_table(self, category: str) -> tuple[float, ...]:
        return self.correct_scores.get(category, self.pooled_correct_scores)

    def quantile_at(self, table: Sequence[float], u: float) -> float:
        """The inverse empirical CDF of a quantile table (scores, box fractions) at ``u`` in [0, 1]."""
        return float(np.interp(u, self.quantile_levels, table))



def pick_label(options: Sequence[tuple[str, float]], u: float) -> str:
    """The option whose cumulative probability interval holds ``u`` (the last one for rounding leftovers)."""
    acc = 0.0
    for label, p in options:
        acc += p
        if u < acc:
            return label
    return options[-1][0]


def touches_border(box_xyxy_px: Sequence[int], width_px: int, height_px: int) -> bool:
    """``t`` of the module docstring: the box (u_min, v_min, u_max, v_max) touches the image's border."""
    u0, v0, u1, v1 = box_xyxy_px
    return u0 <= 0 or v0 <= 0 or u1 >= width_px or v1 >= height_px
