"""The detector interface and the box utilities every detector shares.

A :class:`Detector` turns one RGB-D frame into :class:`~finder.types.Detection` objects whose
labels are canonical names of :mod:`finder.vocabulary` (a COCO "couch" arrives as ``sofa``).
Boxes are (u_min, v_min, u_max, v_max) pixels, inclusive-exclusive.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from finder.errors import FinderError
from finder.types import Detection, RgbdFrame
from finder.vocabulary import canonical_name

BoxXyxy = tuple[int, int, int, int]


class DetectorError(FinderError):
    """A detector cannot run: bad input, or a model that does not fit its adapter."""


class WeightsNotFoundError(DetectorError, FileNotFoundError):
    """Model weights were asked for at a local path that does not hold them (nothing is downloaded)."""


@runtime_checkable
class Detector(Protocol):
    """RGB(-D) frame -> detections with vocabulary labels, scores in [0, 1], boxes and masks."""

    def detect(self, frame: RgbdFrame) -> list[Detection]: ...


def to_vocabulary(label: str) -> str | None:
    """The canonical vocabulary name of a detector label (COCO name, synonym), or ``None``."""
    return canonical_name(label)


def clip_box(box: Sequence[float], width_px: int, height_px: int) -> BoxXyxy | None:
    """Round a float box outward to whole pixels inside the image; ``None`` if it is empty.

    Corners within 1e-3 px of an integer snap to it (float32 network outputs such as 60.000002).
    """
    eps = 1e-3
    u0 = int(np.clip(np.floor(box[0] + eps), 0, width_px))
    v0 = int(np.clip(np.floor(box[1] + eps), 0, height_px))
    u1 = int(np.clip(np.ceil(box[2] - eps), 0, width_px))
    v1 = int(np.clip(np.ceil(box[3] - eps), 0, height_px))
    if u1 <= u0 or v1 <= v0:
        return None
    return (u0, v0, u1, v1)


def box_mask(box: BoxXyxy, height_px: int, width_px: int) -> NDArray[np.bool_]:
    mask = np.zeros((height_px, width_px), dtype=bool)
    mask[box[1] : box[3], box[0] : box[2]] = True
    return mask


def mask_box(mask: NDArray[np.bool_]) -> BoxXyxy | None:
    """The tight box of a mask's pixels, ``None`` for an empty mask."""
    rows = np.flatnonzero(mask.any(axis=1))
    cols = np.flatnonzero(mask.any(axis=0))
    if rows.size == 0:
        return None
    return (int(cols[0]), int(rows[0]), int(cols[-1]) + 1, int(rows[-1]) + 1)


def box_iou(boxes_a: NDArray[np.float64], boxes_b: NDArray[np.float64]) -> NDArray[np.float64]:
    """Pairwise intersection-over-union of (N, 4) and (M, 4) xyxy boxes -> (N, M)."""
    a = np.asarray(boxes_a, dtype=np.float64).reshape(-1, 4)
    b = np.asarray(boxes_b, dtype=np.float64).reshape(-1, 4)
    iw = np.clip(np.minimum(a[:, None, 2], b[None, :, 2]) - np.maximum(a[:, None, 0], b[None, :, 0]), 0, None)
    ih = np.clip(np.minimum(a[:, None, 3], b[None, :, 3]) - np.maximum(a[:, None, 1], b[None, :, 1]), 0, None)
    inter = iw * ih
    area_a = (a[:, 2] - a[:, 0]) * (a[:, 3] - a[:, 1])
    area_b = (b[:, 2] - b[:, 0]) * (b[:, 3] - b[:, 1])
    union = area_a[:, None] + area_b[None, :] - inter
    return np.where(union > 0.0, inter / np.where(union > 0.0, union, 1.0), 0.0)


def nms(boxes: NDArray[np.float64], scores: NDArray[np.float64], iou_threshold: float) -> list[int]:
    """Class-agnostic greedy non-maximum suppression -> kept indices, best score first.

    Ties in score keep the lower index first, so the result does not depend on sort stability.
    """
    if not 0.0 <= iou_threshold <= 1.0:
        raise DetectorError(f"iou_threshold must be in [0, 1], got {iou_threshold}")
    s = np.asarray(scores, dtype=np.float64).ravel()
    order = list(np.lexsort((np.arange(s.size), -s)))
    boxes = np.asarray(boxes, dtype=np.float64).reshape(-1, 4)
    keep: list[int] = []
    while order:
        best = int(order.pop(0))
        keep.append(best)
        if not order:
            break
        ious = box_iou(boxes[best : best + 1], boxes[np.array(order)])[0]
        order = [i for i, iou in zip(order, ious, strict=True) if iou <= iou_threshold]
    return keep


def check_rgb(frame: RgbdFrame) -> NDArray[np.uint8]:
    """The frame's RGB image, checked to be (H, W, 3) uint8 matching the intrinsics."""
    rgb = np.asarray(frame.rgb)
    intr = frame.intrinsics
    if rgb.shape != (intr.height_px, intr.width_px, 3):
        raise DetectorError(f"rgb shape {rgb.shape} != ({intr.height_px}, {intr.width_px}, 3)")
    if rgb.dtype != np.uint8:
        raise DetectorError(f"rgb dtype must be uint8, got {rgb.dtype}")
    return rgb
