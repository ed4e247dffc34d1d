"""The calibrated semantic camera: detections from the segmentation, drawn from a model fitted to a real detector.

Like :class:`~twin.sim.semantic_camera.SemanticCamera` it reads the per-pixel body ids of a capture
and a body id -> (instance, category) map, but its error model is measured: a
:class:`CalibratedDetectorModel`, fitted by ``benchmarks/fit_detector_model.py`` to judged frames of
the real detector (``benchmarks/bench_detection.py``), and shipped as JSON in
``twin/sim/detector_models/``. The model describes the detector at one score threshold ``s0``.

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

The draws per instance are four uniforms (detect, confuse, label, score) and per false positive four
uniforms and two normals, whatever the outcomes: given its generator the camera is deterministic, and
the stream does not depend on which branch an earlier draw took.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any, get_args

import numpy as np
from numpy.typing import NDArray

from finder.errors import ConfigError, parse_strict_json, read_bounded, short_repr
from finder.perception.detector import mask_box
from finder.types import Detection, RgbdFrame
from finder.vocabulary import canonical_name
from twin.sim.semantic_camera import InstanceKey, SegmentedCapture, instance_masks
from twin.sim.sim_config import RendererChoice

MODEL_FORMAT = "calibrated-detector"
MODEL_VERSION = 1
DETECTOR_MODELS_DIR = Path(__file__).resolve().parent / "detector_models"
DEFAULT_DETECTOR_MODEL = DETECTOR_MODELS_DIR / "ssd_mobilenet_v2_coco.json"
MAX_MODEL_BYTES = 1024 * 1024  # a model is a few hundred lines
MAX_INT_DIGITS = 12
RENDERERS: tuple[str, ...] = get_args(RendererChoice)
PROBABILITY_SUM_TOLERANCE = 1e-3  # a label distribution's probabilities (rounded in the file) sum to 1 within this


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
    asset_converter: str  # worlds.assets.convert.CONVERTER_VERSION of the furniture's meshes and textures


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
    ) -> float:  # fmt: skip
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
    ) -> float:  # fmt: skip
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


def _pick(options: Sequence[tuple[str, float]], u: float) -> str:
    """The option whose cumulative probability interval holds ``u`` (the last one for rounding leftovers)."""
    acc = 0.0
    for label, p in options:
        acc += p
        if u < acc:
            return label
    return options[-1][0]


def _normal_cdf(x: float) -> float:
    return 0.5 * (1.0 + math.erf(x / math.sqrt(2.0)))


def touches_border(box_xyxy_px: Sequence[int], width_px: int, height_px: int) -> bool:
    """``t`` of the module docstring: the box (u_min, v_min, u_max, v_max) touches the image's border."""
    u0, v0, u1, v1 = box_xyxy_px
    return u0 <= 0 or v0 <= 0 or u1 >= width_px or v1 >= height_px


class CalibratedCamera:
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
        self._body_to_object = dict(body_to_object)
        self._instance_assets = dict(instance_assets) if instance_assets is not None else {}
        self._rng = rng

    def detect_capture(self, capture: SegmentedCapture) -> list[Detection]:
        return self.detect(capture.frame, capture.body_ids)

    def detect(self, frame: RgbdFrame, body_ids: NDArray[np.int32]) -> list[Detection]:
        """Detections of one frame: reported instances in body-id order, then the false positives."""
        if body_ids.shape != frame.depth_m.shape:
            raise ConfigError(f"body_ids shape {body_ids.shape} != depth shape {frame.depth_m.shape}")
        found: list[Detection] = []
        for instance, (category, mask) in instance_masks(body_ids, self._body_to_object).items():
            det = self._report(frame, category, mask, self._instance_assets.get(str(instance)))
            if det is not None:
                found.append(det)
        found.extend(self._false_positives(body_ids.shape))
        return found

    def _report(self, frame: RgbdFrame, category: str, mask: NDArray[np.bool_], asset: str | None
                ) -> Detection | None:  # fmt: skip
        model = self.model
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
            label = _pick(model.confusion_labels(category), u_label)
            return Detection(label, model.quantile_at(model.confused_scores, u_score), box, mask)
        return None

    def _false_positives(self, shape: tuple[int, ...]) -> list[Detection]:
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
            label = _pick(fp.labels, u_label)
            score = model.quantile_at(model.false_positive_scores, u_score)
            out.append(Detection(label, score, (u0, v0, u0 + bw, v0 + bh), mask))
        return out


# --- reading a model file -------------------------------------------------------------------------------------


class _Fields:
    """Typed reads of one JSON object, every fault a ConfigError naming the field's dotted path."""

    def __init__(self, data: Any, path: str, source: str) -> None:
        if not isinstance(data, dict):
            raise ConfigError(f"{source}: {path or '(top)'} must be an object, got {short_repr(data)}")
        self.data, self.path, self.source = data, path, source

    def name(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def fail(self, key: str, message: str) -> ConfigError:
        return ConfigError(f"{self.source}: {self.name(key)} {message}")

    def get(self, key: str) -> Any:
        if key not in self.data:
            raise self.fail(key, "is missing")
        return self.data[key]

    def obj(self, key: str) -> _Fields:
        return _Fields(self.get(key), self.name(key), self.source)

    def number(self, key: str, lo: float = -math.inf, hi: float = math.inf) -> float:
        value = self.get(key)
        if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
            raise self.fail(key, f"must be a finite number, got {short_repr(value)}")
        if not lo <= value <= hi:
            raise self.fail(key, f"must be in [{lo:g}, {hi:g}], got {short_repr(value)}")
        return float(value)

    def integer(self, key: str, lo: int = 0) -> int:
        value = self.get(key)
        if type(value) is not int or value < lo:
            raise self.fail(key, f"must be an integer >= {lo}, got {short_repr(value)}")
        return value

    def text(self, key: str) -> str:
        value = self.get(key)
        if not isinstance(value, str) or not value:
            raise self.fail(key, f"must be a non-empty string, got {short_repr(value)}")
        return value

    def label(self, key: str, value: Any) -> str:
        """A vocabulary label: its own canonical name (what a Detection carries)."""
        if not isinstance(value, str) or canonical_name(value) != value:
            raise self.fail(key, f"holds {short_repr(value)}, which is not a canonical finder.vocabulary name")
        return value

    def table(self, key: str, length: int, lo: float, hi: float) -> tuple[float, ...]:
        """A quantile table: ``length`` non-decreasing finite numbers in [lo, hi]."""
        values = self.get(key)
        if not isinstance(values, list) or len(values) != length:
            raise self.fail(
                key, f"must be a list of {length} numbers (one per quantile level), got {short_repr(values)}"
            )
        holder = _Fields({str(i): v for i, v in enumerate(values)}, self.name(key), self.source)
        out = tuple(holder.number(str(i), lo, hi) for i in range(length))
        if any(b < a for a, b in itertools.pairwise(out)):
            raise self.fail(key, "must be non-decreasing")
        return out

    def distribution(self, key: str, exclude: str | None = None) -> tuple[tuple[str, float], ...]:
        """An object label -> probability whose probabilities sum to 1 (renormalised), sorted by label."""
        dist = self.obj(key)
        if not dist.data:
            raise self.fail(key, "must name at least one label")
        pairs = []
        for label in sorted(dist.data):
            dist.label(label, label)
            if label == exclude:
                raise dist.fail(label, f"is the category itself: a confusion is another label than {exclude!r}")
            pairs.append((label, dist.number(label, 0.0, 1.0)))
        total = sum(p for _, p in pairs)
        if abs(total - 1.0) > PROBABILITY_SUM_TOLERANCE:
            raise self.fail(key, f"probabilities must sum to 1, got {total:.6g}")
        return tuple((label, p / total) for label, p in pairs)


def _shared_terms(f: _Fields) -> SharedTerms:
    return SharedTerms(
        f.number("intercept"), f.number("log_area"), f.number("log_area_sq"), f.number("distance"),
        f.number("no_depth"), f.number("border"),
    )  # fmt: skip


def detector_model_from_dict(data: Any, source: str = "detector model") -> CalibratedDetectorModel:
    """The model a parsed model file holds; any fault is a ConfigError naming the field."""
    top = _Fields(data, "", source)
    if top.get("format") != MODEL_FORMAT:
        raise top.fail("format", f"must be {MODEL_FORMAT!r}, got {short_repr(top.get('format'))}")
    if type(top.get("version")) is not int or top.get("version") != MODEL_VERSION:
        raise top.fail("version", f"must be {MODEL_VERSION} (the version this build reads), got "
                                  f"{short_repr(top.get('version'))}")  # fmt: skip
    threshold = top.number("score_threshold", 0.0, 1.0)
    raw_labels = top.get("labels")
    if not isinstance(raw_labels, list) or not raw_labels:
        raise top.fail("labels", "must be a non-empty list of vocabulary labels")
    labels = frozenset(top.label("labels", v) for v in raw_labels)

    feats = top.obj("features")
    d_lo = feats.number("distance_min_m", 0.0)
    d_hi = feats.number("distance_max_m", d_lo)

    det = top.obj("detection")
    det_cats = det.obj("categories")
    detection_categories: dict[str, CategoryTerms] = {}
    for name in sorted(det_cats.data):
        det_cats.label(name, name)
        if name not in labels:
            raise det_cats.fail(name, "is not one of the detector's labels: it cannot be reported as itself")
        c = det_cats.obj(name)
        detection_categories[name] = CategoryTerms(
            c.number("intercept"), c.number("log_area"), c.number("distance"), c.integer("instances"),
            c.integer("detected"),
        )  # fmt: skip

    conf = top.obj("confusion")
    conf_cats = conf.obj("categories")
    confusion_categories: dict[str, ConfusionTerms] = {}
    for name in sorted(conf_cats.data):
        conf_cats.label(name, name)
        c = conf_cats.obj(name)
        pairs = c.distribution("labels", exclude=name)
        for label, _ in pairs:
            if label not in labels:
                raise c.fail(f"labels.{label}", "is not one of the detector's labels")
        confusion_categories[name] = ConfusionTerms(
            c.number("intercept"), pairs, c.integer("instances"), c.integer("confused")
        )

    scores = top.obj("scores")
    raw_levels = scores.get("quantile_levels")
    if not isinstance(raw_levels, list) or len(raw_levels) < 2:
        raise scores.fail("quantile_levels", "must be a list of at least two levels from 0 to 1")
    levels = scores.table("quantile_levels", len(raw_levels), 0.0, 1.0)
    if levels[0] != 0.0 or levels[-1] != 1.0 or any(b <= a for a, b in itertools.pairwise(levels)):
        raise scores.fail("quantile_levels", "must rise strictly from 0 to 1")
    k = len(levels)
    correct = scores.obj("correct")
    correct_scores: dict[str, tuple[float, ...]] = {}
    per_category = correct.obj("categories")
    for name in sorted(per_category.data):
        per_category.label(name, name)
        correct_scores[name] = per_category.table(name, k, threshold, 1.0)

    fp = top.obj("false_positives")
    fp_mean = fp.number("mean_per_frame", 0.0, 100.0)
    if fp_mean > 0.0:
        fp_labels = fp.distribution("labels")
        for label, _ in fp_labels:
            if label not in labels:
                raise fp.fail(f"labels.{label}", "is not one of the detector's labels")
        widths = fp.table("width_fraction_quantiles", k, 0.0, 1.0)
        heights = fp.table("height_fraction_quantiles", k, 0.0, 1.0)
        fp_scores = scores.table("false_positive", k, threshold, 1.0)
    else:
        fp_labels, widths, heights, fp_scores = (), (), (), ()
    false_positives = FalsePositiveModel(fp_mean, fp_labels, widths, heights,
                                         fp.number("size_copula_correlation", -1.0, 1.0))  # fmt: skip

    assets = _asset_terms(top) if "assets" in top.data else {}

    rendering = top.obj("rendering")
    renderer = rendering.text("renderer")
    if renderer not in RENDERERS:
        raise rendering.fail("renderer", f"must be one of {', '.join(RENDERERS)}, got {short_repr(renderer)}")
    fitted = top.obj("fitted_on")
    raw_seeds = fitted.get("world_seeds")
    if not isinstance(raw_seeds, list) or any(type(s) is not int for s in raw_seeds):
        raise fitted.fail("world_seeds", "must be a list of integers (the houses the model was fitted on)")
    return CalibratedDetectorModel(
        detector=top.text("detector"),
        score_threshold=threshold,
        labels=labels,
        log_area_center=feats.number("log_area_center"),
        log_area_min=feats.number("log_area_min", -50.0, 0.0),
        distance_center_m=feats.number("distance_center_m"),
        distance_min_m=d_lo,
        distance_max_m=d_hi,
        detection_shared=_shared_terms(det.obj("shared")),
        detection_categories=MappingProxyType(detection_categories),
        confusion_shared=_shared_terms(conf.obj("shared")),
        confusion_categories=MappingProxyType(confusion_categories),
        quantile_levels=levels,
        pooled_correct_scores=correct.table("pooled", k, threshold, 1.0),
        correct_scores=MappingProxyType(correct_scores),
        confused_scores=scores.table("confused", k, threshold, 1.0) if confusion_categories else (),
        false_positive_scores=fp_scores,
        false_positives=false_positives,
        rendering=Rendering(
            rendering.integer("width_px", 1),
            rendering.integer("height_px", 1),
            renderer,
            rendering.text("lighting"),
            rendering.text("asset_converter"),
        ),
        fitted_world_seeds=tuple(raw_seeds),
        fitted_frames=fitted.integer("frames"),
        fitted_instances=fitted.integer("instances"),
        assets=MappingProxyType(assets),
    )


def _asset_terms(top: _Fields) -> dict[str, AssetTerms]:
    """The optional ``assets`` section: asset id -> {category, detection, confusion, instances, detected, confused}."""
    section = top.obj("assets")
    out: dict[str, AssetTerms] = {}
    for asset in sorted(section.data):
        if not asset.strip():
            raise section.fail(repr(asset), "is not an asset id (an empty name)")
        a = section.obj(asset)
        category = a.label("category", a.text("category"))
        instances = a.integer("instances")
        detected, confused = a.integer("detected"), a.integer("confused")
        if detected + confused > instances:
            raise a.fail("instances", f"must be at least detected + confused ({detected} + {confused}), got "
                                      f"{instances}")  # fmt: skip
        out[asset] = AssetTerms(category, a.number("detection"), a.number("confusion"), instances, detected, confused)
    return out


def detector_model_from_json(raw: bytes | str, source: str = "detector model") -> CalibratedDetectorModel:
    """Parse and check the text of a model file (strict JSON: NaN and Infinity are refused)."""
    data = parse_strict_json(raw, source, ConfigError, "detector model", MAX_MODEL_BYTES, MAX_INT_DIGITS)
    return detector_model_from_dict(data, source)


def load_detector_model(path: Path | None = None) -> CalibratedDetectorModel:
    """The model of a JSON file; ``None``: the shipped SSD-MobileNet-v2 COCO model."""
    path = DEFAULT_DETECTOR_MODEL if path is None else Path(path)
    raw = read_bounded(path, MAX_MODEL_BYTES, ConfigError, "detector model")
    return detector_model_from_json(raw, f"detector model {path}")
