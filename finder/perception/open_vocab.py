"""Open-vocabulary and YOLO-family detector adapters over user-supplied local weights.

- :class:`OwlVitDetector`: OWL-ViT (transformers ``OwlViTForObjectDetection``) queried with a
  prompt per vocabulary label;
- :class:`GroundingDinoDetector`: Grounding DINO (transformers zero-shot object detection);
- :class:`YoloOnnxDetector`: a YOLOv5/v7/v8/11-style COCO ONNX export, run by onnxruntime (the ``yolo``
  extra) or OpenCV DNN (which cannot run some exports, e.g. YOLO11's).

Each adapter takes an already built model and processor (tests build tiny random ones), and a
``from_local`` constructor that loads both from a directory the user gives, never the network.
Masks are the box refined by depth, like the SSD detector; a box-prompted segmenter (MobileSAM)
can replace them through :class:`finder.perception.segmenters.SegmentingDetector`.
"""

from __future__ import annotations

import importlib.util
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, get_args

import cv2
import numpy as np
from numpy.typing import NDArray

from finder.errors import ConfigError
from finder.perception.coco_labels import COCO_90_LABELS
from finder.perception.detector import DetectorError, check_rgb, clip_box, nms, to_vocabulary
from finder.perception.local_models import require_module, require_path
from finder.perception.masks import DepthMaskConfig, depth_refined_mask
from finder.perception.text_embedders import PLACEHOLDER, apply_prompt
from finder.types import Detection, RgbdFrame

COCO_80_NAMES: tuple[str, ...] = tuple(COCO_90_LABELS[k] for k in sorted(COCO_90_LABELS))


@dataclass(frozen=True)
class OpenVocabConfig:
    """``labels``: vocabulary names queried; ``prompt``: each label's query text."""

    labels: tuple[str, ...]
    prompt: str = "a photo of a {x}"
    score_threshold: float = 0.2
    nms_iou_threshold: float = 0.5
    depth_mask: DepthMaskConfig = field(default_factory=DepthMaskConfig)

    def __post_init__(self) -> None:
        if not self.labels:
            raise ConfigError("OpenVocabConfig.labels must name at least one category")
        if PLACEHOLDER not in self.prompt:
            raise ConfigError(f"OpenVocabConfig.prompt needs a {PLACEHOLDER} placeholder")
        if not 0.0 <= self.score_threshold <= 1.0:
            raise ConfigError("OpenVocabConfig.score_threshold must be in [0, 1]")


def cxcywh_to_xyxy(boxes: NDArray[np.float64], width_px: int, height_px: int) -> NDArray[np.float64]:
    """Normalised (cx, cy, w, h) boxes -> pixel (u0, v0, u1, v1)."""
    b = np.asarray(boxes, dtype=np.float64).reshape(-1, 4)
    scale = np.array([width_px, height_px, width_px, height_px])
    return (
        np.stack([b[:, 0] - b[:, 2] / 2, b[:, 1] - b[:, 3] / 2, b[:, 0] + b[:, 2] / 2, b[:, 1] + b[:, 3] / 2], 1)
        * scale
    )


def build_detections(
    frame: RgbdFrame,
    boxes_xyxy: NDArray[np.float64],
    scores: NDArray[np.float64],
    labels: list[str],
    score_threshold: float,
    nms_iou_threshold: float,
    depth_mask: DepthMaskConfig,
) -> list[Detection]:
    """Threshold, class-agnostic NMS, vocabulary mapping (unknown labels dropped), depth masks."""
    h, w = frame.depth_m.shape
    keep = [i for i in range(len(labels)) if scores[i] >= score_threshold and to_vocabulary(labels[i])]
    if not keep:
        return []
    order = nms(boxes_xyxy[keep], scores[keep], nms_iou_threshold)
    out: list[Detection] = []
    for j in order:
        i = keep[j]
        box = clip_box(boxes_xyxy[i], w, h)
        label = to_vocabulary(labels[i])
        if box is not None and label is not None:
            out.append(
                Detection(label, float(min(scores[i], 1.0)), box, depth_refined_mask(frame.depth_m, box, depth_mask))
            )
    return out


class OwlVitDetector:
    """OWL-ViT: per box, the best-scoring text query (sigmoid of its logit) is its label."""

    def __init__(self, model: Any, processor: Any, config: OpenVocabConfig) -> None:
        self.model = model.eval()
        self.processor = processor
        self.config = config
        self._queries = apply_prompt(config.prompt, config.labels)

    @classmethod
    def from_local(cls, path: Path | str, config: OpenVocabConfig) -> OwlVitDetector:
        p = require_path(path, "OWL-ViT")
        tf = require_module("transformers", "transformers")
        model = tf.OwlViTForObjectDetection.from_pretrained(str(p), local_files_only=True)
        return cls(model, tf.OwlViTProcessor.from_pretrained(str(p), local_files_only=True), config)

    def detect(self, frame: RgbdFrame) -> list[Detection]:
        torch = require_module("torch", "torch")
        rgb = check_rgb(frame)
        inputs = self.processor(text=[self._queries], images=rgb, return_tensors="pt", padding=True)
        with torch.no_grad():
            out = self.model(**inputs)
        probs = torch.sigmoid(out.logits[0]).numpy().astype(np.float64)  # (boxes, queries)
        if probs.shape[1] != len(self._queries):
            raise DetectorError(f"OWL-ViT returned {probs.shape[1]} query scores for {len(self._queries)} queries")
        best = probs.argmax(axis=1)
        h, w = rgb.shape[:2]
        boxes = cxcywh_to_xyxy(out.pred_boxes[0].numpy(), w, h)
        labels = [self.config.labels[int(q)] for q in best]
        cfg = self.config
        return build_detections(
            frame, boxes, probs.max(axis=1), labels, cfg.score_threshold, cfg.nms_iou_threshold, cfg.depth_mask
        )


class GroundingDinoDetector:
    """Grounding DINO through the transformers processor's grounded post-processing."""

    def __init__(self, model: Any, processor: Any, config: OpenVocabConfig, text_threshold: float = 0.25) -> None:
        self.model = model.eval()
        self.processor = processor
        self.config = config
        self.text_threshold = text_threshold
        # Grounding DINO takes one lower-case text with phrases separated by " . ".
        self._text = " . ".join(label.lower() for label in config.labels) + " ."

    @classmethod
    def from_local(cls, path: Path | str, config: OpenVocabConfig) -> GroundingDinoDetector:
        p = require_path(path, "Grounding DINO")
        tf = require_module("transformers", "transformers")
        model = tf.AutoModelForZeroShotObjectDetection.from_pretrained(str(p), local_files_only=True)
        return cls(model, tf.AutoProcessor.from_pretrained(str(p), local_files_only=True), config)

    def detect(self, frame: RgbdFrame) -> list[Detection]:
        torch = require_module("torch", "torch")
        rgb = check_rgb(frame)
        h, w = rgb.shape[:2]
        inputs = self.processor(images=rgb, text=self._text, return_tensors="pt")
        with torch.no_grad():
            out = self.model(**inputs)
        result = self.processor.post_process_grounded_object_detection(
            out, inputs["input_ids"], threshold=self.config.score_threshold,
            text_threshold=self.text_threshold, target_sizes=[(h, w)],
        )[0]
        labels = [str(x) for x in result.get("text_labels", result.get("labels", []))]
        boxes = np.asarray(result["boxes"], dtype=np.float64).reshape(-1, 4)
        scores = np.asarray(result["scores"], dtype=np.float64).ravel()
        cfg = self.config
        return build_detections(
            frame, boxes, scores, labels, cfg.score_threshold, cfg.nms_iou_threshold, cfg.depth_mask
        )


def decode_yolo_output(
    output: NDArray[np.float32], input_size_px: int, width_px: int, height_px: int, score_threshold: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.int64]]:
    """A YOLOv8-style head (1, 4 + C, N) (or its transpose) -> pixel boxes, scores, class indices.

    Boxes are (cx, cy, w, h) in input pixels of an ``input_size_px`` square, returned scaled to a
    ``width_px`` x ``height_px`` image (the image stretched to the square; a letterboxing caller passes
    the square's own size and maps the boxes back itself); YOLOv5 heads with an objectness column
    (5 + C) are detected by shape and multiplied through.
    """
    a = np.asarray(output, dtype=np.float64).squeeze(0)
    if a.ndim != 2:
        raise DetectorError(f"YOLO output must be (1, 4 + C, N), got {np.shape(output)}")
    widths = (4 + len(COCO_80_NAMES), 5 + len(COCO_80_NAMES))
    if a.shape[0] in widths and a.shape[1] not in widths:
        a = a.T  # (4 + C, N) -> (N, 4 + C)
    n_cols = a.shape[1]
    if n_cols == 5 + len(COCO_80_NAMES):
        cls_scores = a[:, 5:] * a[:, 4:5]
    elif n_cols == 4 + len(COCO_80_NAMES):
        cls_scores = a[:, 4:]
    else:
        raise DetectorError(f"YOLO output has {n_cols} columns; expected 84 (v8) or 85 (v5) for COCO")
    cls = cls_scores.argmax(axis=1)
    scores = cls_scores.max(axis=1)
    keep = scores >= score_threshold
    b = a[keep, :4] / input_size_px
    return cxcywh_to_xyxy(b, width_px, height_px), scores[keep], cls[keep].astype(np.int64)


YoloRuntime = Literal["auto", "onnxruntime", "opencv"]
YOLO_RUNTIMES: tuple[str, ...] = get_args(YoloRuntime)
Forward = Callable[[NDArray[np.float32]], NDArray[np.float32]]


class YoloOnnxDetector:
    """A COCO YOLO ONNX export from a local file whose one output is the raw head, (1, 84 | 85, N) or its
    transpose, without NMS in the graph (YOLOv8 / YOLO11 ``export format=onnx``, run with YOLO11n;
    YOLOv7's ``export.py --grid`` without ``--end2end`` should give the same, untried). The square input
    (the model's own size where its input shape is fixed, else ``input_size_px``) is letterboxed as
    Ultralytics trains (``letterbox=False``: the image stretched to the square, as some exports expect).

    ``runtime``: ``onnxruntime`` (the ``yolo`` extra; runs any opset, one thread: episodes run one per
    core), ``opencv`` (OpenCV DNN, always installed, its own threads; it cannot parse some exports, e.g.
    YOLO11's) or ``auto``, onnxruntime where it imports.
    """

    def __init__(self, onnx_path: Path | str, input_size_px: int = 640, score_threshold: float = 0.35,
                 nms_iou_threshold: float = 0.5, runtime: YoloRuntime = "auto", letterbox: bool = True
                 ) -> None:
        p = require_path(onnx_path, "YOLO ONNX")
        if runtime not in YOLO_RUNTIMES:
            raise ConfigError(f"YoloOnnxDetector runtime must be one of {', '.join(YOLO_RUNTIMES)}, not {runtime!r}")
        if runtime == "auto":
            runtime = "onnxruntime" if importlib.util.find_spec("onnxruntime") is not None else "opencv"
        self.runtime = runtime
        self._forward, model_size = _onnxruntime_forward(p) if runtime == "onnxruntime" else (_opencv_forward(p), None)
        self.input_size_px = model_size or input_size_px
        self.score_threshold = score_threshold
        self.nms_iou_threshold = nms_iou_threshold
        self.letterbox = letterbox
        self.depth_mask = DepthMaskConfig()

    def detect(self, frame: RgbdFrame) -> list[Detection]:
        rgb = check_rgb(frame)
        h, w = rgb.shape[:2]
        s = self.input_size_px
        if not self.letterbox:
            blob = np.asarray(cv2.dnn.blobFromImage(rgb, 1.0 / 255.0, (s, s), swapRB=False), dtype=np.float32)
            boxes, scores, cls = decode_yolo_output(self._forward(blob), s, w, h, self.score_threshold)
        else:  # scaled to fit, centred on grey (114), the odd pixel right / below
            scale = s / max(w, h)
            nw, nh = round(w * scale), round(h * scale)
            x0, y0 = (s - nw) // 2, (s - nh) // 2
            canvas = np.full((s, s, 3), 114, dtype=np.uint8)
            canvas[y0:y0 + nh, x0:x0 + nw] = cv2.resize(rgb, (nw, nh), interpolation=cv2.INTER_LINEAR)
            blob = np.asarray(cv2.dnn.blobFromImage(canvas, 1.0 / 255.0), dtype=np.float32)
            boxes, scores, cls = decode_yolo_output(self._forward(blob), s, s, s, self.score_threshold)
            boxes = (boxes - np.array([x0, y0, x0, y0])) / scale
        labels = [COCO_80_NAMES[int(c)] for c in cls]
        return build_detections(
            frame, boxes, scores, labels, self.score_threshold, self.nms_iou_threshold, self.depth_mask
        )


def _opencv_forward(path: Path) -> Forward:
    hint = "onnxruntime (the yolo extra) runs more exports"
    try:
        net = cv2.dnn.readNetFromONNX(str(path))
    except cv2.error as exc:
        raise DetectorError(f"OpenCV DNN could not load the YOLO model {path} ({hint}): {exc}") from exc
    if net.empty():
        raise DetectorError(f"OpenCV DNN could not load the YOLO model {path}: an empty network ({hint})")

    def forward(blob: NDArray[np.float32]) -> NDArray[np.float32]:
        net.setInput(blob)
        try:
            return np.asarray(net.forward(), dtype=np.float32)
        except cv2.error as exc:  # some graphs load and then fail (YOLO11's): onnxruntime runs them
            raise DetectorError(f"OpenCV DNN cannot run the YOLO model {path} ({hint}): {exc}") from exc

    return forward


def _onnxruntime_forward(path: Path) -> tuple[Forward, int | None]:
    """The session's forward pass, and its square input size where the model fixes one."""
    ort = require_module("onnxruntime", "onnxruntime (the yolo extra)")
    options = ort.SessionOptions()
    options.intra_op_num_threads = 1
    options.inter_op_num_threads = 1
    try:
        session = ort.InferenceSession(str(path), options, providers=["CPUExecutionProvider"])
    except Exception as exc:  # onnxruntime raises its own exception types for a bad file
        raise DetectorError(f"onnxruntime could not load the YOLO model {path}: {exc}") from exc
    model_input = session.get_inputs()[0]
    height, width = [*model_input.shape, None, None][2:4]
    fixed = height if isinstance(height, int) and height == width else None

    def forward(blob: NDArray[np.float32]) -> NDArray[np.float32]:
        return np.asarray(session.run(None, {model_input.name: blob})[0], dtype=np.float32)

    return forward, fixed
