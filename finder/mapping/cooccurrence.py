"""Object-to-Object (OtO) score map, paper Eq. 5.

W (L x K) holds the cosine similarities between scene-object and target embeddings; it is
recomputed only when the vocabulary or the target list changes, and each text is embedded once
per episode. ``V_OtO[j] = sum_i M_s[i] * W[i, j]`` is one tensordot over the label axis.

Eq. 5 puts the score on object cells only, and a frontier reads the unified map within 0.25 m of its
midpoint, so most frontiers read no OtO at all (``benchmarks/oto_signal.py``: AUC 0.52 for that
read-out against 0.68 for the best co-occurring object within 2 m). ``OtoConfig(readout="neighbourhood")``
spreads it: a cell holds the best cosine W[l, t] among the labels l with evidence within ``radius_m``
(on a coarse grid), and a cell with none the mean over the labels seen (no information, not "no
objects here": otherwise the channel would only count objects).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from finder.errors import ConfigError, FinderError
from finder.perception.embedding import TextEmbedder

FloatArray32 = NDArray[np.float32]
_BLOCK_COLUMNS = 2048


@dataclass(frozen=True)
class OtoConfig:
    readout: Literal["cell", "neighbourhood"] = "cell"  # "cell": Eq. 5 as printed
    radius_m: float = 1.5  # neighbourhood: labels with evidence this near count
    evidence_min: float = 0.5  # neighbourhood: a cell holds a label when its evidence reaches this
    coarse_cells: int = 5  # neighbourhood: computed on blocks of this many cells a side (0.25 m at 0.05 m)

    def __post_init__(self) -> None:
        if self.readout not in ("cell", "neighbourhood"):
            raise ConfigError(f"OtoConfig.readout must be 'cell' or 'neighbourhood', got {self.readout!r}")
        if not (self.radius_m > 0.0 and 0.0 < self.evidence_min <= 1.0 and self.coarse_cells >= 1):
            raise ConfigError("OtoConfig: radius_m > 0, evidence_min in (0, 1] and coarse_cells >= 1")


class EmbeddingError(FinderError, ValueError):
    """A text embedder returned the wrong shape, non-finite values or a zero vector."""


class CooccurrenceMatrix:
    """Caches text embeddings and the L x K cosine matrix for the current (labels, targets)."""

    def __init__(self, embedder: TextEmbedder) -> None:
        self._embedder = embedder
        self._vectors: dict[str, FloatArray32] = {}
        self._key: tuple[tuple[str, ...], tuple[str, ...]] | None = None
        self._matrix: FloatArray32 = np.zeros((0, 0), dtype=np.float32)
        self.recomputations = 0  # how often W was rebuilt (for tests and diagnostics)

    def matrix(self, labels: Sequence[str], targets: Sequence[str]) -> FloatArray32:
        key = (tuple(labels), tuple(targets))
        if key != self._key:
            self._embed_missing([*key[0], *key[1]])
            lab = self._stack(key[0])
            tgt = self._stack(key[1])
            self._matrix = (lab @ tgt.T).astype(np.float32)
            self._key = key
            self.recomputations += 1
        return self._matrix

    def _stack(self, texts: tuple[str, ...]) -> FloatArray32:
        if not texts:
            dim = next(iter(self._vectors.values())).size if self._vectors else 1
            return np.zeros((0, dim), dtype=np.float32)
        return np.stack([self._vectors[t] for t in texts])

    def _embed_missing(self, texts: list[str]) -> None:
        todo = list(dict.fromkeys(t for t in texts if t not in self._vectors))
        if not todo:
            return
        emb = np.asarray(self._embedder.embed(todo), dtype=np.float32)
        if emb.ndim != 2 or emb.shape[0] != len(todo):
            raise EmbeddingError(f"embedder returned shape {emb.shape} for {len(todo)} texts")
        known_dims = {v.size for v in self._vectors.values()}
        if known_dims and known_dims != {emb.shape[1]}:
            raise EmbeddingError(f"embedder changed dimension from {known_dims} to {emb.shape[1]}")
        norms = np.linalg.norm(emb, axis=1)
        if not np.all(np.isfinite(emb)) or np.any(norms < 1e-8):
            bad = [t for t, n in zip(todo, norms, strict=True) if not n >= 1e-8]
            raise EmbeddingError(f"embedder returned a zero or non-finite vector for {bad or todo}")
        for text, vec, n in zip(todo, emb, norms, strict=True):
            self._vectors[text] = vec / n  # re-normalise defensively: W must be cosines


def oto_scores(semantic: FloatArray32, W: FloatArray32) -> FloatArray32:
    """Eq. 5: (L x ...) semantic evidence and (L x K) W -> (K x ...) scores."""
    if semantic.shape[0] != W.shape[0]:
        raise EmbeddingError(f"semantic map has {semantic.shape[0]} labels but W has {W.shape[0]} rows")
    k = W.shape[1]
    out = np.zeros((k, *semantic.shape[1:]), dtype=np.float32)
    if W.shape[0] == 0 or k == 0:
        return out
    src = np.ascontiguousarray(semantic, dtype=np.float32).reshape(W.shape[0], -1)
    dst = out.reshape(k, -1)
    Wt = np.ascontiguousarray(W.T, dtype=np.float32)
    # Column blocks keep each product below OpenBLAS's threading threshold: on a loaded 2-core
    # machine its threads made K = 8 two orders of magnitude slower than K = 3.
    for start in range(0, src.shape[1], _BLOCK_COLUMNS):
        stop = start + _BLOCK_COLUMNS
        dst[:, start:stop] = Wt @ src[:, start:stop]
    return out


def neighbourhood_oto(semantic: FloatArray32, W: FloatArray32, resolution_m: float, config: OtoConfig) -> FloatArray32:
    """(L x H x W) evidence and (L x K) W -> (K x H x W): per cell the best W[l, t] among the labels with
    evidence >= ``evidence_min`` within ``radius_m``, or the mean of W[:, t] where no label is that near."""
    labels, k = W.shape
    height, width = semantic.shape[1:]
    out = np.zeros((k, height, width), dtype=np.float32)
    if labels == 0 or k == 0 or height == 0 or width == 0:
        return out
    b = config.coarse_cells
    ch, cw = -(-height // b), -(-width // b)
    padded = np.zeros((labels, ch * b, cw * b), dtype=bool)
    padded[:, :height, :width] = semantic >= config.evidence_min
    present: NDArray[np.bool_] = np.any(padded.reshape(labels, ch, b, cw, b), axis=(2, 4))  # anywhere in the block
    reach = config.radius_m / (resolution_m * b)
    best = np.full((k, ch, cw), -np.inf, dtype=np.float32)
    for i in np.flatnonzero(np.any(present, axis=(1, 2))):
        near = ndimage.distance_transform_edt(~present[i]) <= reach
        best = np.where(near[None], np.maximum(best, W[i][:, None, None]), best)
    neutral = W.mean(axis=0).astype(np.float32)[:, None, None]
    coarse = np.where(np.isfinite(best), best, neutral)
    return np.ascontiguousarray(coarse.repeat(b, axis=1).repeat(b, axis=2)[:, :height, :width])
