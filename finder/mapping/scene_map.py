"""Scene-to-Object (StO) score map, paper Eq. 2-4, for K targets at once (K x H x W).

With the cone C^t of this frame and the stored confidence C^{t-1}:
  V~_j  = C^t * S_j                                             (Eq. 2)
  V_j^t = (C^t * V~_j + C^{t-1} * V_j^{t-1}) / (C^t + C^{t-1})  (Eq. 3, as printed)
  C^t   = ((C^t)^2 + (C^{t-1})^2) / (C^t + C^{t-1})             (Eq. 4)
Read literally, Eq. 3's numerator is (C^t)^2 S_j. The paper says the update follows its ref. [23],
VLFM, whose code (``vlfm/mapping/value_map.py``) takes the confidence-weighted average of the raw
score, (C^{t-1} V^{t-1} + C^t S_j) / (C^{t-1} + C^t): ``numerator="vlfm"``, the default, reads it
so; ``numerator="literal"`` keeps the printed form (the ``finder_eq3_literal`` ablation).

VLFM's code also floors the cone at ``min_confidence`` (0.25: a lit cell's cone c becomes
0.25 + 0.75 c) and ignores an observation whose confidence is below ``decision_threshold`` (0.35)
and below the stored one. Both are off by default (0 and 0) and on for the VLFM-style baseline.
``cone`` says which cells a frame updates: those the occupancy ray-cast saw (``"visibility"``, the
default: up to the first obstacle of each bearing, obstacle cells left out), or VLFM's cone cut at
each image column's farthest depth (``"column_depth"``, :mod:`finder.mapping.value_cone`);
:class:`finder.mapping.maps.FinderMaps` reads it.
Cells where C^t + C^{t-1} = 0 keep their values. One confidence map is shared by all targets
(Eq. 4 does not depend on the target).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from finder.errors import ConfigError, FinderError
from finder.mapping.grid import GridSpec, IntArray

FloatArray32 = NDArray[np.float32]


class ScoreError(FinderError, ValueError):
    """Scene scores that do not match the target list (missing, extra, or not finite)."""


@dataclass(frozen=True)
class SceneToObjectConfig:
    numerator: Literal["vlfm", "literal"] = "vlfm"  # C^t S_j (ref. [23]'s code) or C^t V~_j = (C^t)^2 S_j
    min_confidence: float = 0.0  # VLFM: 0.25, the cone rescaled from [0, 1] to [min_confidence, 1]
    decision_threshold: float = 0.0  # VLFM: 0.35, weaker new observations that are also below C^{t-1} are ignored
    cone: Literal["visibility", "column_depth"] = "visibility"  # VLFM: column_depth

    def __post_init__(self) -> None:
        if self.numerator not in ("vlfm", "literal"):
            raise ConfigError(f"SceneToObjectConfig.numerator must be 'vlfm' or 'literal', got {self.numerator!r}")
        if not (0.0 <= self.min_confidence < 1.0 and 0.0 <= self.decision_threshold <= 1.0):
            raise ConfigError("SceneToObjectConfig needs 0 <= min_confidence < 1 and 0 <= decision_threshold <= 1")
        if self.cone not in ("visibility", "column_depth"):
            raise ConfigError(f"SceneToObjectConfig.cone must be visibility or column_depth, got {self.cone!r}")


class SceneToObjectMap:
    """Value channels V (K x H x W) and the shared confidence C (H x W)."""

    def __init__(
        self, spec: GridSpec, targets: Sequence[str] = (), config: SceneToObjectConfig | None = None
    ) -> None:
        self.spec = spec
        self.config = config or SceneToObjectConfig()
        self._targets: tuple[str, ...] = ()
        self.values = np.zeros((0, *spec.shape), dtype=np.float32)
        self.confidence = np.zeros(spec.shape, dtype=np.float32)
        self.set_targets(targets)

    @property
    def targets(self) -> tuple[str, ...]:
        return self._targets

    def set_targets(self, targets: Sequence[str]) -> None:
        """Keep the channels of retained targets, add zero channels for new ones, drop the rest."""
        targets = tuple(targets)
        if len(set(targets)) != len(targets):
            raise ScoreError(f"duplicate target names in {targets}")
        if targets == self._targets:
            return
        new = np.zeros((len(targets), *self.spec.shape), dtype=np.float32)
        for j, name in enumerate(targets):
            if name in self._targets:
                new[j] = self.values[self._targets.index(name)]
        self.values = new
        self._targets = targets

    def drop_target(self, name: str) -> None:
        if name not in self._targets:
            raise ScoreError(f"{name!r} is not a current target {self._targets}")
        self.set_targets([t for t in self._targets if t != name])

    def score_vector(
        self, scores: Mapping[str, float] | Sequence[float] | NDArray[np.floating]
    ) -> FloatArray32:
        """Scene scores as a float32 vector in target order; a dict must name every target."""
        if isinstance(scores, Mapping):
            missing = [t for t in self._targets if t not in scores]
            if missing:
                raise ScoreError(f"scene scores are missing targets {missing}")
            vec = np.array([scores[t] for t in self._targets], dtype=np.float32)
        else:
            vec = np.asarray(scores, dtype=np.float32).reshape(-1)
            if vec.size != len(self._targets):
                raise ScoreError(f"got {vec.size} scene scores for {len(self._targets)} targets")
        if not np.all(np.isfinite(vec)):
            raise ScoreError(f"scene scores must be finite, got {vec.tolist()}")
        return vec

    def update(self, flat_index: IntArray, cone: FloatArray32, scores: FloatArray32) -> None:
        """Eq. 2-4 on the cells ``flat_index`` with this frame's cone values ``cone``."""
        cfg = self.config
        # A subnormal cone value is no observation: c * S would round up to c itself (values above S).
        lit = cone >= np.finfo(np.float32).tiny
        idx, c = flat_index[lit], cone[lit]
        if cfg.min_confidence > 0.0:
            c = np.float32(cfg.min_confidence) + np.float32(1.0 - cfg.min_confidence) * c
        conf = self.confidence.reshape(-1)
        c_prev = conf[idx]
        if cfg.decision_threshold > 0.0:
            keep = ~((c < cfg.decision_threshold) & (c < c_prev))
            idx, c, c_prev = idx[keep], c[keep], c_prev[keep]
        if idx.size == 0:
            return
        denom = c + c_prev
        if self._targets:
            vals = self.values.reshape(len(self._targets), -1)
            observed = c * scores[:, None]  # V~ (Eq. 2); also VLFM's numerator term C^t S_j
            if cfg.numerator == "literal":
                observed = c * observed  # C^t (.) V~ (Eq. 3 as printed)
            vals[:, idx] = (observed + c_prev * vals[:, idx]) / denom  # Eq. 3
        conf[idx] = (c * c + c_prev * c_prev) / denom  # Eq. 4
