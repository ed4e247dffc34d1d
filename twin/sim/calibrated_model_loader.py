"""Reading a calibrated detector model file (``twin/sim/detector_models/*.json``, the format ``calibrated-detector``).

The file is strict JSON (no NaN or Infinity) and every field is checked: types, bounds, canonical vocabulary
labels, quantile tables that do not fall, label distributions that sum to 1. Every fault is a ConfigError
naming the field's dotted path. The model it gives is :class:`twin.sim.calibrated_model.CalibratedDetectorModel`.
"""

from __future__ import annotations

import itertools
import math
from pathlib import Path
from types import MappingProxyType
from typing import Any, get_args

from finder.errors import ConfigError, parse_strict_json, read_bounded, short_repr
from finder.numbers import finite_number, span_text
from finder.vocabulary import canonical_name
from twin.sim.calibrated_model import (
    AssetTerms,
    CalibratedDetectorModel,
    CategoryTerms,
    ConfusionTerms,
    FalsePositiveModel,
    Rendering,
    SharedTerms,
)
from twin.sim.sim_config import RendererChoice

MODEL_FORMAT = "calibrated-detector"
MODEL_VERSION = 1
DETECTOR_MODELS_DIR = Path(__file__).resolve().parent / "detector_models"
DEFAULT_DETECTOR_MODEL = DETECTOR_MODELS_DIR / "ssd_mobilenet_v2_coco.json"
MAX_MODEL_BYTES = 1024 * 1024  # a model is a few hundred lines
MAX_INT_DIGITS = 12
RENDERERS: tuple[str, ...] = get_args(RendererChoice)
PROBABILITY_SUM_TOLERANCE = 1e-3  # a label distribution's probabilities (rounded in the file) sum to 1 within this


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
        if finite_number(value) is None:
            raise self.fail(key, f"must be a finite number, got {short_repr(value)}")
        number = finite_number(value, lo, hi)
        if number is None:
            raise self.fail(key, f"must be in {span_text(lo, hi)}, got {short_repr(value)}")
        return number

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
    )


def detector_model_from_dict(data: Any, source: str = "detector model") -> CalibratedDetectorModel:
    """The model a parsed model file holds; any fault is a ConfigError naming the field."""
    top = _Fields(data, "", source)
    if top.get("format") != MODEL_FORMAT:
        raise top.fail("format", f"must be {MODEL_FORMAT!r}, got {short_repr(top.get('format'))}")
    if type(top.get("version")) is not int or top.get("version") != MODEL_VERSION:
        raise top.fail("version", f"must be {MODEL_VERSION} (the version this build reads), got "
                                  f"{short_repr(top.get('version'))}")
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
        )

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
                                         fp.number("size_copula_correlation", -1.0, 1.0))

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
                                      f"{instances}")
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
