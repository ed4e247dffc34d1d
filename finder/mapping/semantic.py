"""Semantic map M_s (paper Sec. IV-B): L x H x W evidence per scene-object category.

Each detection's mask is sampled at the projected depth pixels; its points inside the height
band land in grid cells (the top-down projection of the paper's [42]). Per frame and category,
a hit cell's evidence moves towards 1 by ``hit_gain * score`` of the remaining gap (saturating
in [0, 1]); every other category's evidence in the cells seen this frame decays by
``visible_decay`` (looking at a place and not seeing the object there is evidence against it;
places out of view keep their evidence). The vocabulary grows as new labels appear.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from finder.errors import ConfigError
from finder.mapping.grid import GridSpec, IntArray
from finder.mapping.projection import FrameError, ProjectedDepth
from finder.mapping.visibility import Visibility
from finder.types import Detection

FloatArray32 = NDArray[np.float32]


@dataclass(frozen=True)
class SemanticConfig:
    min_z_m: float = 0.02  # points below are floor (masks bleed onto it)
    max_z_m: float = 2.5
    hit_gain: float = 0.5
    visible_decay: float = 0.1
    min_score: float = 0.0  # detections scoring below are ignored
    initial_capacity: int = 8  # channels allocated before the vocabulary must grow

    def __post_init__(self) -> None:
        if not self.min_z_m < self.max_z_m:
            raise ConfigError("SemanticConfig: min_z_m must be below max_z_m")
        if not 0.0 < self.hit_gain <= 1.0:
            raise ConfigError(f"SemanticConfig.hit_gain must be in (0, 1], got {self.hit_gain}")
        if not 0.0 <= self.visible_decay < 1.0:
            raise ConfigError(f"SemanticConfig.visible_decay must be in [0, 1), got {self.visible_decay}")
        if self.initial_capacity < 1:
            raise ConfigError("SemanticConfig.initial_capacity must be >= 1")


class SemanticMap:
    """Per-category evidence on a fixed grid; channel order is the order labels first appeared."""

    def __init__(self, spec: GridSpec, config: SemanticConfig | None = None) -> None:
        self.spec = spec
        self.config = config or SemanticConfig()
        self._labels: list[str] = []
        self._index: dict[str, int] = {}
        self._data = np.zeros((self.config.initial_capacity, *spec.shape), dtype=np.float32)

    @property
    def labels(self) -> tuple[str, ...]:
        return tuple(self._labels)

    @property
    def evidence(self) -> FloatArray32:
        """The L x H x W map (a view; do not write to it)."""
        return self._data[: len(self._labels)]

    def channel(self, label: str) -> FloatArray32:
        if label not in self._index:
            raise KeyError(f"label {label!r} is not in the semantic vocabulary {self.labels}")
        return self._data[self._index[label]]

    def add_labels(self, labels: Sequence[str]) -> None:
        for label in labels:
            if label in self._index:
                continue
            if len(self._labels) == self._data.shape[0]:
                grown = np.zeros((2 * self._data.shape[0], *self.spec.shape), dtype=np.float32)
                grown[: self._data.shape[0]] = self._data
                self._data = grown
            self._index[label] = len(self._labels)
            self._labels.append(label)

    def update(self, proj: ProjectedDepth, detections: Sequence[Detection], vis: Visibility) -> None:
        """Decay what was seen, then add this frame's detections (see the module docstring)."""
        labels, cells, scores = self._hits(proj, detections)
        seen = np.union1d(vis.flat_index, vis.hit_flat_index)
        flat = self._data.reshape(self._data.shape[0], -1)
        old = flat[labels, cells]
        if self._labels and seen.size and self.config.visible_decay > 0.0:
            flat[: len(self._labels), seen] *= np.float32(1.0 - self.config.visible_decay)
        flat[labels, cells] = old + self.config.hit_gain * scores * (1.0 - old)

    def _hits(
        self, proj: ProjectedDepth, detections: Sequence[Detection]
    ) -> tuple[IntArray, IntArray, FloatArray32]:
        """Unique (label index, flat cell, best score) triples of this frame's detections."""
        cfg = self.config
        z = proj.points_world[:, 2]
        rows, cols = self.spec.world_to_cell(proj.points_world[:, 0], proj.points_world[:, 1])
        usable = (z >= cfg.min_z_m) & (z <= cfg.max_z_m) & self.spec.contains_cell(rows, cols)
        point_cell = rows * self.spec.width_cells + cols
        parts: list[tuple[IntArray, IntArray, FloatArray32]] = []
        for det in detections:
            if not (det.score >= cfg.min_score) or not np.isfinite(det.score):
                continue
            on = usable & _sample_mask(det, proj)
            if not on.any():
                continue
            self.add_labels([det.label])
            cells = np.unique(point_cell[on])
            label = np.full(cells.size, self._index[det.label], dtype=np.int64)
            parts.append((label, cells, np.full(cells.size, min(1.0, det.score), dtype=np.float32)))
        if not parts:
            return np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, np.float32)
        lab = np.concatenate([p[0] for p in parts])
        cel = np.concatenate([p[1] for p in parts])
        sco = np.concatenate([p[2] for p in parts])
        order = np.lexsort((-sco, cel, lab))  # best score first within each (label, cell)
        key = lab[order] * (self.spec.height_cells * self.spec.width_cells) + cel[order]
        _, first = np.unique(key, return_index=True)
        keep = order[first]
        return lab[keep], cel[keep], sco[keep]


def _sample_mask(det: Detection, proj: ProjectedDepth) -> NDArray[np.bool_]:
    mask = np.asarray(det.mask)
    if mask.shape != proj.image_shape:
        raise FrameError(f"detection {det.label!r}: mask shape {mask.shape} does not match the depth image")
    return mask[proj.v_px, proj.u_px].astype(bool)
