"""Object masks from a detection box: refined by depth (the default) or by GrabCut.

Depth refinement keeps the box pixels whose depth lies near the object's depth: the nearest
well-supported depth in the central part of the box, where the object (not the floor in front
of a bed) is most likely to be, and in front of the wall it stands against.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from finder.errors import ConfigError
from finder.perception.detector import BoxXyxy, box_mask


@dataclass(frozen=True)
class DepthMaskConfig:
    """``bin_m``: spacing of candidate depths; ``band_m``: kept half-width around the object depth;
    ``centre_fraction``: side fraction of the central box region the depth is taken from;
    ``min_valid_px``: fewer valid depth pixels than this and the plain box is returned;
    ``min_share``: support a nearer surface needs, relative to the best one, to be the object."""

    bin_m: float = 0.05
    band_m: float = 0.25
    centre_fraction: float = 0.5
    min_valid_px: int = 10
    min_share: float = 0.5

    def __post_init__(self) -> None:
        if self.bin_m <= 0.0 or self.band_m <= 0.0:
            raise ConfigError("DepthMaskConfig: bin_m and band_m must be > 0")
        if not 0.0 < self.centre_fraction <= 1.0:
            raise ConfigError("DepthMaskConfig: centre_fraction must be in (0, 1]")


def _central(box: BoxXyxy, fraction: float) -> BoxXyxy:
    u0, v0, u1, v1 = box
    du = (u1 - u0) * (1.0 - fraction) / 2.0
    dv = (v1 - v0) * (1.0 - fraction) / 2.0
    cu0, cv0 = int(u0 + du), int(v0 + dv)
    return (cu0, cv0, max(int(np.ceil(u1 - du)), cu0 + 1), max(int(np.ceil(v1 - dv)), cv0 + 1))


def object_depth_m(depths_m: NDArray[np.floating], bin_m: float, band_m: float, min_share: float) -> float:
    """The depth of the nearest well-supported surface among ``depths_m``.

    Each candidate depth (bin centres ``bin_m`` apart) is supported by the values within
    ``band_m`` of it; the nearest candidate with at least ``min_share`` of the best support wins
    (an object in front of the wall it stands against), and its supporting values' median is returned.
    """
    d = np.sort(np.asarray(depths_m, dtype=np.float64).ravel())
    centres = np.arange(d[0], d[-1] + bin_m, bin_m)
    support = np.searchsorted(d, centres + band_m, side="right") - np.searchsorted(d, centres - band_m, side="left")
    best = int(np.flatnonzero(support >= min_share * support.max())[0])
    lo, hi = np.searchsorted(d, centres[best] - band_m), np.searchsorted(d, centres[best] + band_m, side="right")
    return float(np.median(d[lo:hi]))


def depth_refined_mask(
    depth_m: NDArray[np.float32], box: BoxXyxy, config: DepthMaskConfig | None = None
) -> NDArray[np.bool_]:
    """Pixels inside ``box`` within ``band_m`` of the object's depth mode (0 depth = invalid)."""
    cfg = config or DepthMaskConfig()
    h, w = depth_m.shape
    cu0, cv0, cu1, cv1 = _central(box, cfg.centre_fraction)
    centre = depth_m[cv0:cv1, cu0:cu1]
    valid = centre[np.isfinite(centre) & (centre > 0.0)]
    if valid.size < cfg.min_valid_px:
        return box_mask(box, h, w)
    mode = object_depth_m(valid, cfg.bin_m, cfg.band_m, cfg.min_share)
    mask = np.zeros((h, w), dtype=bool)
    u0, v0, u1, v1 = box
    patch = depth_m[v0:v1, u0:u1]
    with np.errstate(invalid="ignore"):
        mask[v0:v1, u0:u1] = np.isfinite(patch) & (patch > 0.0) & (np.abs(patch - mode) <= cfg.band_m)
    return mask


def grabcut_mask(
    rgb: NDArray[np.uint8], box: BoxXyxy, iterations: int = 3, seed: int = 0, max_side_px: int = 160
) -> NDArray[np.bool_]:
    """OpenCV GrabCut initialised with the box; falls back to the box if GrabCut finds nothing.

    GrabCut runs on a crop of the box with a 10 % margin, shrunk so its longer side is at most
    ``max_side_px`` (full-resolution GrabCut takes seconds), and the mask is scaled back up.
    Its k-means draws from OpenCV's own generator, so that is re-seeded with ``seed`` first
    (the same frame and box always give the same mask).
    """
    h, w = rgb.shape[:2]
    u0, v0, u1, v1 = box
    if u1 - u0 < 3 or v1 - v0 < 3:
        return box_mask(box, h, w)
    mu, mv = max((u1 - u0) // 10, 2), max((v1 - v0) // 10, 2)
    cu0, cv0, cu1, cv1 = max(u0 - mu, 0), max(v0 - mv, 0), min(u1 + mu, w), min(v1 + mv, h)
    scale = min(1.0, max_side_px / max(cu1 - cu0, cv1 - cv0))
    crop = np.ascontiguousarray(rgb[cv0:cv1, cu0:cu1, ::-1])  # OpenCV wants BGR
    small = cv2.resize(crop, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA) if scale < 1.0 else crop
    sh, sw = small.shape[:2]
    rect_u0, rect_v0 = int((u0 - cu0) * scale), int((v0 - cv0) * scale)
    rect = (rect_u0, rect_v0, max(min(int((u1 - cu0) * scale), sw) - rect_u0, 1),
            max(min(int((v1 - cv0) * scale), sh) - rect_v0, 1))
    labels = np.zeros((sh, sw), dtype=np.uint8)
    bgd = np.zeros((1, 65), dtype=np.float64)
    fgd = np.zeros((1, 65), dtype=np.float64)
    cv2.setRNGSeed(seed)
    try:
        cv2.grabCut(small, labels, rect, bgd, fgd, iterations, cv2.GC_INIT_WITH_RECT)
    except cv2.error:
        return box_mask(box, h, w)
    fg = ((labels == cv2.GC_FGD) | (labels == cv2.GC_PR_FGD)).astype(np.uint8)
    fg = cv2.resize(fg, (cu1 - cu0, cv1 - cv0), interpolation=cv2.INTER_NEAREST)
    mask = np.zeros((h, w), dtype=bool)
    mask[cv0:cv1, cu0:cu1] = fg.astype(bool)
    mask &= box_mask(box, h, w)
    return mask if mask.any() else box_mask(box, h, w)
