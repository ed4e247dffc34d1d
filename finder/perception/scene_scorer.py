"""Scene scorers S(I, o_t) for the StO map: one score per target for the current view.

The default :class:`CaptionSceneScorer` is offline and uses only what perception reports for
this frame: it writes the detections (labels ordered by salience = score x sqrt(pixel area),
repeated labels merged) as a short scene description, embeds it, and returns its cosine with
each target prompt, the caption-style approach of the paper's refs [24]-[30]. It never sees
simulator state. Image-text adapters (BLIP-2, CLIP) live in :mod:`finder.perception.vlm_scorers`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from finder.errors import ConfigError
from finder.perception.embedding import TextEmbedder
from finder.perception.text_embedders import PLACEHOLDER, apply_prompt
from finder.types import Detection, RgbdFrame


@runtime_checkable
class SceneScorer(Protocol):
    """(frame, this frame's detections, K target names) -> float32 (K,) scene-target scores."""

    def score(
        self, frame: RgbdFrame, detections: Sequence[Detection], targets: Sequence[str]
    ) -> NDArray[np.float32]: ...


@dataclass(frozen=True)
class CaptionScorerConfig:
    """``scene_template`` wraps the object list ``{x}``; ``empty_scene`` is used when nothing is seen."""

    target_prompt: str = "a photo of a {x}"
    scene_template: str = "a photo of {x}"
    empty_scene: str = "a photo of an empty room"
    max_objects: int = 8
    min_score: float = 0.3
    min_area_fraction: float = 0.001

    def __post_init__(self) -> None:
        for name in ("target_prompt", "scene_template"):
            if PLACEHOLDER not in getattr(self, name):
                raise ConfigError(f"CaptionScorerConfig.{name} needs a {PLACEHOLDER} placeholder")
        if self.max_objects < 1:
            raise ConfigError("CaptionScorerConfig.max_objects must be >= 1")


def _article(word: str) -> str:
    return "an" if word[:1].lower() in "aeiou" else "a"


def _join(phrases: Sequence[str]) -> str:
    return phrases[0] if len(phrases) == 1 else ", ".join(phrases[:-1]) + " and " + phrases[-1]


def salient_labels(
    detections: Sequence[Detection], image_area_px: int, config: CaptionScorerConfig
) -> list[tuple[str, int]]:
    """(label, count) of the visible objects, most salient first (ties by label)."""
    salience: dict[str, float] = {}
    counts: dict[str, int] = {}
    for d in detections:
        area = int(np.count_nonzero(d.mask))
        if d.score < config.min_score or area < config.min_area_fraction * image_area_px:
            continue
        salience[d.label] = salience.get(d.label, 0.0) + d.score * math.sqrt(area)
        counts[d.label] = counts.get(d.label, 0) + 1
    ranked = sorted(salience, key=lambda lab: (-salience[lab], lab))[: config.max_objects]
    return [(lab, counts[lab]) for lab in ranked]


def describe_scene(detections: Sequence[Detection], image_area_px: int, config: CaptionScorerConfig) -> str:
    """A caption of this frame's detections, e.g. "a photo of a sink and two chairs"."""
    numbers = {2: "two", 3: "three", 4: "four"}
    phrases = [
        f"{_article(lab)} {lab}" if n == 1 else f"{numbers.get(n, 'several')} {lab}s"
        for lab, n in salient_labels(detections, image_area_px, config)
    ]
    if not phrases:
        return config.empty_scene
    return config.scene_template.replace(PLACEHOLDER, _join(phrases))


class CaptionSceneScorer:
    """The offline default :class:`SceneScorer`: cosine(caption of detections, target prompt)."""

    def __init__(self, embedder: TextEmbedder, config: CaptionScorerConfig | None = None) -> None:
        self.embedder = embedder
        self.config = config or CaptionScorerConfig()

    def describe(self, frame: RgbdFrame, detections: Sequence[Detection]) -> str:
        return describe_scene(detections, frame.intrinsics.width_px * frame.intrinsics.height_px, self.config)

    def score(self, frame: RgbdFrame, detections: Sequence[Detection], targets: Sequence[str]) -> NDArray[np.float32]:
        if not targets:
            return np.zeros(0, dtype=np.float32)
        scene = self.embedder.embed([self.describe(frame, detections)])
        target_vecs = self.embedder.embed(apply_prompt(self.config.target_prompt, targets))
        return np.clip(target_vecs @ scene[0], -1.0, 1.0).astype(np.float32)
