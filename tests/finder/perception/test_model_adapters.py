"""Open-vocabulary detectors, SAM masks and image-text scorers: decoding by hand, plumbing on tiny models."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

from finder.errors import ConfigError
from finder.perception.detector import WeightsNotFoundError
from finder.perception.open_vocab import (
    GroundingDinoDetector,
    OpenVocabConfig,
    OwlVitDetector,
    YoloOnnxDetector,
    cxcywh_to_xyxy,
    decode_yolo_output,
)
from finder.perception.segmenters import SamBoxSegmenter, SegmentingDetector
from finder.perception.vlm_scorers import Blip2ItmScorer, ClipScorer
from finder.types import CameraIntrinsics

from .frames import box_detection, make_frame

DEPTH = np.full((120, 160), 2.0, dtype=np.float32)


def _rgb() -> np.ndarray:
    return np.random.default_rng(0).integers(0, 255, (120, 160, 3)).astype(np.uint8)


def test_cxcywh_boxes_scale_to_pixels() -> None:
    np.testing.assert_allclose(cxcywh_to_xyxy(np.array([[0.5, 0.5, 0.5, 0.25]]), 160, 120), [[40, 45, 120, 75]])


def test_yolo_decoding_v8_and_v5_heads() -> None:
    v8 = np.zeros((1, 84, 3), dtype=np.float32)
    v8[0, :4, 0] = [320, 320, 64, 128]  # centre box in a 640 input
    v8[0, 4 + 62, 0] = 0.9  # class index 62 of the 80 = "tv"
    v8[0, 4 + 0, 1] = 0.1  # person, below threshold
    boxes, scores, cls = decode_yolo_output(v8, 640, 160, 120, 0.25)
    np.testing.assert_allclose(boxes, [[72, 48, 88, 72]])
    assert scores.tolist() == pytest.approx([0.9]) and cls.tolist() == [62]
    v5 = np.zeros((1, 2, 85), dtype=np.float32)
    v5[0, 0, :5] = [320, 320, 64, 128, 0.5]
    v5[0, 0, 5 + 57] = 0.8  # couch, objectness 0.5 -> 0.4
    _, scores5, cls5 = decode_yolo_output(v5, 640, 160, 120, 0.25)
    assert scores5.tolist() == pytest.approx([0.4]) and cls5.tolist() == [57]


def _tv_head() -> np.ndarray:
    head = np.zeros((1, 84, 3), dtype=np.float32)
    head[0, :4, 0] = [320, 320, 64, 128]  # centre box in a 640 input
    head[0, 4 + 62, 0] = 0.9  # tv
    head[0, :4, 1] = [100, 100, 50, 50]
    head[0, 4 + 57, 1] = 0.6  # couch -> the vocabulary's "sofa"
    head[0, 4 + 0, 2] = 0.9  # person: no vocabulary label, dropped
    return head


@pytest.mark.parametrize(
    ("letterbox", "tv", "sofa"),
    [  # 160x120 into 640: letterboxed x4 with 80 px of grey above and below, or stretched x4 / x5.33
        (True, (72, 44, 88, 76), (18, 0, 32, 12)),  # couch: y -1.25-11.25 clipped at 0
        (False, (72, 48, 88, 72), (18, 14, 32, 24)),  # couch: x 18.75-31.25, y 14.06-23.44, rounded out
    ],
)
def test_yolo_onnx_file_runs_in_onnxruntime(tmp_path: Path, letterbox: bool, tv: tuple[int, ...],
                                            sofa: tuple[int, ...]) -> None:
    pytest.importorskip("onnxruntime")
    from .tiny_onnx import constant_head_model

    path = tmp_path / "tiny_yolo.onnx"
    path.write_bytes(constant_head_model(_tv_head()))
    det = YoloOnnxDetector(path, score_threshold=0.25, letterbox=letterbox)
    out = det.detect(make_frame(DEPTH, rgb=_rgb()))
    assert det.runtime == "onnxruntime"  # auto: installed
    assert [(d.label, d.box_xyxy_px) for d in out] == [("tv", tv), ("sofa", sofa)]
    assert out[0].score == pytest.approx(0.9) and out[0].mask.shape == (120, 160) and out[0].mask.any()


def test_a_portrait_frame_is_letterboxed_left_and_right_and_a_fixed_input_size_is_the_models(tmp_path: Path) -> None:
    pytest.importorskip("onnxruntime")
    from .tiny_onnx import constant_head_model

    head = np.zeros((1, 84, 1), dtype=np.float32)
    head[0, :4, 0] = [160, 160, 64, 128]  # centre of a 320 input
    head[0, 4 + 62, 0] = 0.9
    path = tmp_path / "fixed_320.onnx"
    path.write_bytes(constant_head_model(head, (1, 3, 320, 320)))
    det = YoloOnnxDetector(path, score_threshold=0.25)  # asks 640, the model fixes 320
    assert det.input_size_px == 320
    portrait = CameraIntrinsics(120, 160, 100.0, 100.0, 60.0, 80.0)
    depth = np.full((160, 120), 2.0, dtype=np.float32)  # 120 wide, 160 high -> x2, 40 px grey each side
    out = det.detect(make_frame(depth, intr=portrait))
    assert [(d.label, d.box_xyxy_px) for d in out] == [("tv", (44, 48, 76, 112))]  # x (128-40)/2 .. (192-40)/2


def test_a_graph_opencv_cannot_read_is_a_detector_error_naming_onnxruntime(tmp_path: Path) -> None:
    from finder.perception.detector import DetectorError

    from .tiny_onnx import constant_head_model

    path = tmp_path / "tiny_yolo.onnx"
    path.write_bytes(constant_head_model(_tv_head()))  # OpenCV DNN cannot build a graph of a constant alone
    with pytest.raises(DetectorError, match="onnxruntime"):
        YoloOnnxDetector(path, runtime="opencv").detect(make_frame(DEPTH, rgb=_rgb()))


def test_yolo_runtime_is_checked(tmp_path: Path) -> None:
    from .tiny_onnx import constant_head_model

    path = tmp_path / "tiny_yolo.onnx"
    path.write_bytes(constant_head_model(_tv_head()))
    with pytest.raises(ConfigError, match="runtime"):
        YoloOnnxDetector(path, runtime="tensorrt")  # type: ignore[arg-type]


def test_missing_weights_are_clear_errors(tmp_path: Path) -> None:
    cfg = OpenVocabConfig(labels=("tv",))
    for load in (
        lambda: OwlVitDetector.from_local(tmp_path / "owl", cfg),
        lambda: GroundingDinoDetector.from_local(tmp_path / "gdino", cfg),
        lambda: YoloOnnxDetector(tmp_path / "yolov7.onnx"),
        lambda: SamBoxSegmenter.from_local(tmp_path / "mobile_sam"),
        lambda: Blip2ItmScorer.from_local(tmp_path / "blip2"),
        lambda: ClipScorer.from_local("ViT-B-32", tmp_path / "clip.bin"),
    ):
        with pytest.raises(WeightsNotFoundError, match="nothing is downloaded"):
            load()
    with pytest.raises(ConfigError):
        OpenVocabConfig(labels=())


class _FixedOwl:
    """Stands in for OWL-ViT with fixed logits: box 0 = sofa (0.88), box 1 = nothing, box 2 = tv."""

    def eval(self) -> _FixedOwl:
        return self

    def __call__(self, **_: Any) -> SimpleNamespace:
        import torch

        logits = torch.tensor([[[2.0, -3.0], [-5.0, -5.0], [-4.0, 1.0]]])
        boxes = torch.tensor([[[0.25, 0.5, 0.25, 0.5], [0.5, 0.5, 0.1, 0.1], [0.75, 0.5, 0.25, 0.5]]])
        return SimpleNamespace(logits=logits, pred_boxes=boxes)


@pytest.mark.slow
def test_owlvit_decoding_with_fixed_outputs() -> None:
    pytest.importorskip("torch")
    det = OwlVitDetector(_FixedOwl(), lambda **_: {}, OpenVocabConfig(labels=("couch", "tv"), score_threshold=0.5))
    out = det.detect(make_frame(DEPTH, rgb=_rgb()))
    assert [(d.label, d.box_xyxy_px) for d in out] == [("sofa", (20, 30, 60, 90)), ("tv", (100, 30, 140, 90))]
    assert out[0].score == pytest.approx(1.0 / (1.0 + np.exp(-2.0)), rel=1e-5)


@pytest.mark.slow
def test_owlvit_plumbing_on_a_tiny_random_model(tmp_path: Path) -> None:
    pytest.importorskip("transformers")
    from .tiny_models import owlvit

    model, processor = owlvit(tmp_path)
    det = OwlVitDetector(model, processor, OpenVocabConfig(labels=("tv", "bed", "toilet"), score_threshold=0.0))
    out = det.detect(make_frame(DEPTH, rgb=_rgb()))
    assert out and all(d.label in ("tv", "bed", "toilet") and d.mask.shape == (120, 160) for d in out)
    assert [d.score for d in out] == sorted((d.score for d in out), reverse=True)


@pytest.mark.slow
def test_sam_masks_replace_detector_masks_on_a_tiny_random_model() -> None:
    pytest.importorskip("transformers")
    from .tiny_models import sam

    model, processor = sam()

    class Boxes:
        def detect(self, frame: Any) -> list[Any]:
            return [box_detection("tv", (10, 10, 60, 50)), box_detection("bed", (80, 40, 150, 110))]

    out = SegmentingDetector(Boxes(), SamBoxSegmenter(model, processor)).detect(make_frame(DEPTH, rgb=_rgb()))
    assert [(d.label, d.box_xyxy_px) for d in out] == [("tv", (10, 10, 60, 50)), ("bed", (80, 40, 150, 110))]
    assert all(d.mask.shape == (120, 160) and d.mask.dtype == bool and d.mask.any() for d in out)


@pytest.mark.slow
def test_blip2_itm_plumbing_on_a_tiny_random_model(tmp_path: Path) -> None:
    pytest.importorskip("transformers")
    from .tiny_models import blip2_itm

    model, processor = blip2_itm(tmp_path)
    scorer = Blip2ItmScorer(model, processor)
    s = scorer.score(make_frame(DEPTH, rgb=_rgb()), [], ["tv", "bed", "toaster"])
    assert s.shape == (3,) and s.dtype == np.float32 and np.all(np.abs(s) <= 1.0)
    np.testing.assert_array_equal(s, scorer.score(make_frame(DEPTH, rgb=_rgb()), [], ["tv", "bed", "toaster"]))


def test_clip_scorer_is_the_cosine_of_the_embeddings() -> None:
    torch = pytest.importorskip("torch")

    class TwoDimClip:
        def eval(self) -> TwoDimClip:
            return self

        def encode_image(self, image: Any) -> Any:
            return torch.tensor([[3.0, 4.0]])

        def encode_text(self, tokens: Any) -> Any:
            return torch.tensor([[1.0, 0.0], [0.0, 2.0]])

    scorer = ClipScorer(TwoDimClip(), lambda rgb: torch.zeros(3, 8, 8), lambda texts: texts)
    np.testing.assert_allclose(scorer.score(make_frame(DEPTH, rgb=_rgb()), [], ["tv", "bed"]), [0.6, 0.8], rtol=1e-6)
