"""Scorers of the baselines: a scene scorer that scores nothing, and L3MVN's label-similarity frontier scorer.

:class:`NullSceneScorer` is for methods that do not use StO (CoW, nearest frontier, the random
walk, Finder w/o StO): the StO map stays zero and no text is embedded per frame.
:class:`LabelSimilarityScorer` is the zero-shot L3MVN frontier value: the best text cosine between
a current target and the object labels of the semantic map within ``radius_m`` of the frontier
(no image-level score, no StO); a frontier with no labelled object near it scores
``empty_value``. The cosines are the maps' co-occurrence matrix W (the injected embedder).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from finder.errors import ConfigError
from finder.mapping.frontiers import Frontier
from finder.mapping.maps import FinderMaps
from finder.types import Detection, Pose2D, RgbdFrame


class NullSceneScorer:
    """A SceneScorer that gives every target 0 (StO unused)."""

    def score(self, frame: RgbdFrame, detections: Sequence[Detection], targets: Sequence[str]) -> NDArray[np.float32]:
        return np.zeros(len(targets), dtype=np.float32)


@dataclass(frozen=True)
class LabelSimilarityConfig:
    radius_m: float = 2.0  # objects this close to the frontier midpoint describe it
    min_evidence: float = 0.25  # semantic-map evidence that counts as "an object is there"
    empty_value: float = 0.0  # a frontier with no labelled object near it
    distance_weight_per_m: float = 1e-3  # breaks ties towards nearer frontiers

    def __post_init__(self) -> None:
        if self.radius_m <= 0.0 or not 0.0 < self.min_evidence <= 1.0 or self.distance_weight_per_m < 0.0:
            raise ConfigError("LabelSimilarityConfig: radius_m > 0, min_evidence in (0, 1], distance_weight >= 0")


class LabelSimilarityScorer:
    """L3MVN zero-shot FrontierScorer over a FinderMaps' semantic map (see the module docstring)."""

    def __init__(self, maps: FinderMaps, config: LabelSimilarityConfig | None = None) -> None:
        self.maps = maps
        self.config = config or LabelSimilarityConfig()

    @property
    def name(self) -> str:
        return "label_similarity"

    def labels_near(self, x_m: float, y_m: float) -> list[str]:
        """Semantic-map labels with evidence >= min_evidence within radius_m of (x, y)."""
        sem = self.maps.semantic
        if not sem.labels:
            return []
        spec = self.maps.spec
        r = math.ceil(spec.meters_to_cells(self.config.radius_m))
        row, col = (int(v) for v in spec.world_to_cell(x_m, y_m))
        r0, r1 = max(0, row - r), min(spec.height_cells, row + r + 1)
        c0, c1 = max(0, col - r), min(spec.width_cells, col + r + 1)
        if r0 >= r1 or c0 >= c1:
            return []
        yy, xx = np.mgrid[r0:r1, c0:c1]
        cx, cy = spec.cell_to_world(yy, xx)
        disk = np.hypot(cx - x_m, cy - y_m) <= self.config.radius_m
        evidence = sem.evidence[:, r0:r1, c0:c1][:, disk]
        if evidence.shape[1] == 0:
            return []
        present = evidence.max(axis=1) >= self.config.min_evidence
        return [lab for lab, p in zip(sem.labels, present, strict=True) if p]

    def similarity(self, x_m: float, y_m: float) -> float:
        """max over nearby labels and current targets of cosine(label, target), or empty_value."""
        near = set(self.labels_near(x_m, y_m))
        if not near or not self.maps.targets:
            return self.config.empty_value
        W = self.maps.cooccurrence_matrix()  # L x K cosines
        rows = [i for i, lab in enumerate(self.maps.semantic.labels) if lab in near]
        return float(W[rows].max())

    def score(self, frontier: Frontier, robot: Pose2D) -> float:
        distance = math.hypot(frontier.x_m - robot.x_m, frontier.y_m - robot.y_m)
        return self.similarity(frontier.x_m, frontier.y_m) - self.config.distance_weight_per_m * distance


class SceneMapReset:
    """VLFM's value map belongs to the prompt: a TargetSwitchHook that clears StO values and confidence."""

    def __init__(self, maps: FinderMaps) -> None:
        self.maps = maps
        self.resets = 0

    def __call__(self, target: str) -> None:
        scene = self.maps.scene
        scene.values[...] = 0.0
        scene.confidence[...] = 0.0
        self.resets += 1
