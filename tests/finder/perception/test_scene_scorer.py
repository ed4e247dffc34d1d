"""The caption-style scene scorer on hand-built frames."""

from __future__ import annotations

import numpy as np
import pytest

from finder.errors import ConfigError
from finder.perception.embedding import TextEmbedder
from finder.perception.scene_scorer import CaptionSceneScorer, CaptionScorerConfig, SceneScorer, describe_scene
from finder.perception.text_embedders import HashingEmbedder

from .frames import INTR, box_detection, make_frame

AREA = INTR.width_px * INTR.height_px
KITCHEN = [
    box_detection("refrigerator", (0, 0, 50, 110), 0.9),
    box_detection("oven", (60, 50, 100, 100), 0.8),
    box_detection("sink", (110, 50, 150, 80), 0.7),
]


def test_description_orders_by_salience_and_counts_repeats() -> None:
    cfg = CaptionScorerConfig()
    dets = [
        box_detection("chair", (0, 0, 10, 10), 0.9),
        box_detection("dining table", (20, 20, 80, 80), 0.8),
        box_detection("chair", (100, 0, 110, 10), 0.8),
        box_detection("tv", (0, 100, 3, 102), 0.9),  # 6 px < 0.1 % of the image: ignored
        box_detection("oven", (50, 0, 90, 20), 0.2),  # below min_score
    ]
    assert describe_scene(dets, AREA, cfg) == "a photo of a dining table and two chairs"
    assert describe_scene([], AREA, cfg) == "a photo of an empty room"
    assert describe_scene(KITCHEN, AREA, cfg) == "a photo of a refrigerator, an oven and a sink"


def test_scores_are_cosines_with_each_target_prompt() -> None:
    e = HashingEmbedder()
    scorer = CaptionSceneScorer(e)
    assert isinstance(scorer, SceneScorer)
    frame = make_frame(np.zeros((120, 160), dtype=np.float32))
    s = scorer.score(frame, KITCHEN, ["toaster", "sink"])
    caption = e.embed(["a photo of a refrigerator, an oven and a sink"])[0]
    expected = e.embed(["a photo of a toaster", "a photo of a sink"]) @ caption
    np.testing.assert_allclose(s, expected, rtol=1e-5)
    assert s.shape == (2,) and s.dtype == np.float32 and s[1] > s[0]
    assert scorer.score(frame, KITCHEN, []).shape == (0,)


def test_bad_templates_are_config_errors() -> None:
    with pytest.raises(ConfigError, match="scene_template"):
        CaptionScorerConfig(scene_template="a kitchen")


@pytest.mark.slow
def test_minilm_kitchen_view_ranks_toaster_above_bed_and_bathroom_ranks_toilet_first(
    minilm: TextEmbedder,
) -> None:
    scorer = CaptionSceneScorer(minilm)
    frame = make_frame(np.zeros((120, 160), dtype=np.float32))
    targets = ["bed", "toaster", "toilet", "sofa"]
    kitchen = scorer.score(frame, KITCHEN, targets)
    assert targets[int(np.argmax(kitchen))] == "toaster" and kitchen[1] > kitchen[0]
    bathroom = [box_detection("sink", (0, 0, 40, 40)), box_detection("bathtub", (50, 50, 150, 110))]
    assert targets[int(np.argmax(scorer.score(frame, bathroom, targets)))] == "toilet"
    living = [box_detection("tv", (0, 0, 40, 40)), box_detection("coffee table", (50, 50, 150, 110))]
    assert targets[int(np.argmax(scorer.score(frame, living, targets)))] == "sofa"
