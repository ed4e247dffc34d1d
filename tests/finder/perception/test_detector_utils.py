"""Vocabulary mapping, boxes, IoU, NMS, depth-refined masks."""

from __future__ import annotations

import numpy as np
import pytest

from finder.perception.coco_labels import COCO_90_LABELS
from finder.perception.detector import DetectorError, box_iou, clip_box, mask_box, nms, to_vocabulary
from finder.perception.masks import DepthMaskConfig, depth_refined_mask, object_depth_m
from finder.vocabulary import from_coco_id


def test_coco_names_map_to_the_vocabulary() -> None:
    assert to_vocabulary("couch") == "sofa"
    assert to_vocabulary("tv") == "tv"
    assert to_vocabulary("potted plant") == "plant"
    assert to_vocabulary("dining table") == "dining table"
    assert to_vocabulary("Potted_Plant") == "plant"
    assert to_vocabulary("giraffe") is None


def test_coco_label_map_agrees_with_the_vocabulary_ids() -> None:
    assert len(COCO_90_LABELS) == 80 and max(COCO_90_LABELS) == 90
    for coco_id, name in COCO_90_LABELS.items():
        canonical = from_coco_id(coco_id)
        if canonical is not None:
            assert to_vocabulary(name) == canonical, (coco_id, name)
    assert COCO_90_LABELS[63] == "couch" and COCO_90_LABELS[72] == "tv" and COCO_90_LABELS[70] == "toilet"


def test_clip_box_rounds_outward_and_rejects_empty() -> None:
    assert clip_box([10.2, 5.7, 20.1, 9.0], 100, 50) == (10, 5, 21, 9)
    assert clip_box([-5.0, -1.0, 300.0, 80.0], 100, 50) == (0, 0, 100, 50)
    assert clip_box([40.0, 10.0, 40.0, 20.0], 100, 50) is None


def test_box_iou_hand_computed() -> None:
    a = np.array([[0.0, 0.0, 10.0, 10.0]])
    b = np.array([[5.0, 0.0, 15.0, 10.0], [20.0, 20.0, 30.0, 30.0], [0.0, 0.0, 10.0, 10.0]])
    np.testing.assert_allclose(box_iou(a, b), [[50.0 / 150.0, 0.0, 1.0]])


def test_nms_is_class_agnostic_and_keeps_ties_in_index_order() -> None:
    boxes = np.array([[0, 0, 10, 10], [1, 1, 11, 11], [50, 50, 60, 60], [0, 0, 10, 10]], dtype=float)
    scores = np.array([0.5, 0.9, 0.7, 0.9])
    # 1 (0.9) beats 3 (0.9, same score, later index) only by index; 1 suppresses 0 (IoU 0.68) and 3.
    assert nms(boxes, scores, 0.5) == [1, 2]
    assert nms(boxes, scores, 0.99) == [1, 3, 2]  # 0 is a copy of 3 (IoU 1)
    assert nms(boxes, scores, 1.0) == [1, 3, 2, 0]
    with pytest.raises(DetectorError):
        nms(boxes, scores, 1.5)


def test_mask_box_of_mask() -> None:
    m = np.zeros((10, 20), dtype=bool)
    m[2:5, 7:9] = True
    assert mask_box(m) == (7, 2, 9, 5)
    assert mask_box(np.zeros((3, 3), dtype=bool)) is None


def test_object_depth_is_the_nearest_well_supported_surface() -> None:
    d = np.array([1.0] * 2 + [2.01, 2.02, 2.03, 2.04] + [3.0] * 6)
    # the wall at 3 m has 6 values, the object at ~2 m has 4 (>= half of 6), the 2 at 1 m are too few
    assert object_depth_m(d, 0.05, 0.1, 0.5) == pytest.approx(2.025)
    assert object_depth_m(d, 0.05, 0.1, 0.7) == pytest.approx(3.0)


def test_depth_refined_mask_drops_background_inside_box() -> None:
    depth = np.full((40, 40), 4.0, dtype=np.float32)  # wall behind
    depth[10:30, 15:25] = 2.0  # object: a 20 x 10 block in the middle of the box
    depth[12, 16] = 0.0  # an invalid pixel on the object
    mask = depth_refined_mask(depth, (5, 5, 35, 35), DepthMaskConfig(band_m=0.2))
    expected = np.zeros((40, 40), dtype=bool)
    expected[10:30, 15:25] = True
    expected[12, 16] = False
    np.testing.assert_array_equal(mask, expected)


def test_depth_refined_mask_without_depth_is_the_box() -> None:
    mask = depth_refined_mask(np.zeros((20, 20), dtype=np.float32), (2, 3, 8, 9))
    assert mask.sum() == 36 and mask[3:9, 2:8].all()


def test_grabcut_separates_a_coloured_object_from_its_background_deterministically() -> None:
    from finder.perception.masks import grabcut_mask

    rgb = np.full((120, 160, 3), (200, 200, 200), dtype=np.uint8)
    rgb[40:80, 60:100] = (20, 40, 200)  # a blue 40 x 40 block inside a 60 x 70 box
    box = (50, 25, 110, 95)
    mask = grabcut_mask(rgb, box)
    block = np.zeros((120, 160), dtype=bool)
    block[40:80, 60:100] = True
    iou = (mask & block).sum() / (mask | block).sum()
    assert iou > 0.9 and not mask[:, :50].any()  # never outside the box
    np.testing.assert_array_equal(mask, grabcut_mask(rgb, box))
