"""Box-prompted segmenters (SAM / MobileSAM) and a detector wrapper that uses them for masks.

:class:`SamBoxSegmenter` runs a transformers ``SamModel`` (SAM, SlimSAM or a MobileSAM
conversion) from a local directory. :class:`SegmentingDetector` keeps its inner detector's labels,
scores and boxes and swaps in the segmenter's masks, as the paper does with MobileSAM.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from finder.perception.detector import BoxXyxy, Detector, DetectorError, box_mask, check_rgb
from finder.perception.local_models import require_module, require_path
from finder.types import Detection, RgbdFrame


class BoxSegmenter(Protocol):
    """(H, W, 3) RGB + N boxes -> N boolean (H, W) masks."""

    def segment(self, rgb: NDArray[np.uint8], boxes: Sequence[BoxXyxy]) -> list[NDArray[np.bool_]]: ...


class SamBoxSegmenter:
    """SAM-family model + processor; an empty predicted mask falls back to its box."""

    def __init__(self, model: Any, processor: Any, mask_threshold: float = 0.0) -> None:
        self.model = model.eval()
        self.processor = processor
        self.mask_threshold = mask_threshold

    @classmethod
    def from_local(cls, path: Path | str) -> SamBoxSegmenter:
        p = require_path(path, "SAM / MobileSAM")
        tf = require_module("transformers", "transformers")
        model = tf.SamModel.from_pretrained(str(p), local_files_only=True)
        return cls(model, tf.SamProcessor.from_pretrained(str(p), local_files_only=True))

    def segment(self, rgb: NDArray[np.uint8], boxes: Sequence[BoxXyxy]) -> list[NDArray[np.bool_]]:
        if not boxes:
            return []
        torch = require_module("torch", "torch")
        h, w = rgb.shape[:2]
        inputs = self.processor(images=rgb, input_boxes=[[list(map(float, b)) for b in boxes]], return_tensors="pt")
        with torch.no_grad():
            out = self.model(
                pixel_values=inputs["pixel_values"], input_boxes=inputs["input_boxes"], multimask_output=False
            )
        masks = self.processor.post_process_masks(
            out.pred_masks, inputs["original_sizes"], inputs["reshaped_input_sizes"], binarize=False
        )[0]  # (N, 1, H, W) logits at the image size
        logits = masks[:, 0].numpy()
        if logits.shape != (len(boxes), h, w):
            raise DetectorError(f"SAM returned masks of shape {logits.shape}, expected {(len(boxes), h, w)}")
        result = []
        for box, m in zip(boxes, logits > self.mask_threshold, strict=True):
            result.append(m if m.any() else box_mask(box, h, w))
        return result


class SegmentingDetector:
    """Any detector, with its masks replaced by a box-prompted segmenter's."""

    def __init__(self, detector: Detector, segmenter: BoxSegmenter) -> None:
        self.detector = detector
        self.segmenter = segmenter

    def detect(self, frame: RgbdFrame) -> list[Detection]:
        dets = self.detector.detect(frame)
        masks = self.segmenter.segment(check_rgb(frame), [d.box_xyxy_px for d in dets])
        return [replace(d, mask=m) for d, m in zip(dets, masks, strict=True)]
