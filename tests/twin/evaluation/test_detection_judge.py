"""The detection judge and the view sampler on hand-made frames and grids."""

from __future__ import annotations

import math

import numpy as np
import pytest

from finder.mapping.grid import GridSpec, OccupancyGrid
from finder.planning.costmap import CostmapConfig, build_costmap
from twin.evaluation.detection import DetectionTally, ScoredBox, VisibleInstance, judge_frame, visible_instances
from twin.evaluation.found import footprint_distance_m
from twin.evaluation.views import ViewSamplerConfig, draw_view, line_of_sight
from worlds.model import ObjectPose, PlacedObject, World

SOFA = VisibleInstance("s", "sofa", (0, 0, 100, 50), 0.10, 2.0)
CHAIR = VisibleInstance("c", "chair", (200, 0, 240, 60), 0.03, 2.5)
SMALL_TV = VisibleInstance("t", "tv", (300, 100, 310, 110), 0.001, 3.0)


def test_visible_instances_take_box_area_and_median_valid_depth() -> None:
    mask = np.zeros((4, 5), dtype=bool)
    mask[1:3, 1:4] = True
    depth = np.zeros((4, 5), dtype=np.float32)
    depth[1, 1:4] = (1.0, 2.0, 3.0)  # row 2 has no valid depth
    (inst,) = visible_instances({"a": ("bed", mask)}, depth)
    assert inst.box_xyxy_px == (1, 1, 4, 3)
    assert inst.area_fraction == pytest.approx(6 / 20)
    assert inst.distance_m == pytest.approx(2.0)


def test_matching_prefers_the_own_label_and_records_confusions_and_background() -> None:
    detections = [
        ScoredBox("sofa", 0.9, (0, 0, 90, 50)),  # IoU 0.9 with the sofa: a true positive
        ScoredBox("sofa", 0.8, (0, 0, 100, 50)),  # the sofa is taken: nothing else overlaps -> background
        ScoredBox("sofa", 0.7, (200, 0, 240, 60)),  # on the chair: a confusion
        ScoredBox("tv", 0.6, (300, 100, 310, 110)),  # the tiny tv: right, though it is too small to be "in view"
    ]
    judged = judge_frame([SOFA, CHAIR, SMALL_TV], detections)
    kinds = [(m.instance_id, m.true_category, m.correct) for m in judged.detections]
    assert kinds == [("s", "sofa", True), (None, None, False), ("c", "chair", False), ("t", "tv", True)]
    assert judged.detected_as("c") == ("sofa", 0.7)

    tally = DetectionTally(min_area_fraction=0.02, score_threshold=0.65)  # the tv detection falls below
    tally.add(judged)
    assert (tally.categories["sofa"].in_view, tally.categories["sofa"].detected) == (1, 1)
    assert (tally.categories["chair"].in_view, tally.categories["chair"].detected) == (1, 0)
    assert "tv" not in tally.categories  # 0.1% of the image: not in view, and its detection is under 0.65
    assert tally.categories["sofa"].false_positives == 2  # the duplicate and the confusion
    assert tally.confusions == {("chair", "sofa"): 1}
    assert tally.precision == pytest.approx(1 / 3)
    assert tally.recall_over(["sofa", "chair", "tv"]) == (1, 2)


def test_a_low_iou_is_no_match() -> None:
    judged = judge_frame([SOFA], [ScoredBox("sofa", 0.9, (50, 0, 150, 50))])  # IoU 1/3
    assert judged.detections[0].instance_id is None


def _room() -> tuple[World, OccupancyGrid]:
    """A 10 x 10 m free grid with a wall at x = 5 m from y = 0 to 8 m; a 2 x 1 m bed at (2, 5)."""
    spec = GridSpec(0.0, 0.0, 0.1, 100, 100)
    data = np.zeros(spec.shape, dtype=np.int8)
    data[0:80, 50] = 100
    bed = PlacedObject("bed_0", "bed", "box", ObjectPose(2.0, 5.0, 0.0), (2.0, 1.0, 0.5), "r0")
    rows, cols = spec.world_to_cell(np.array([1.0, 3.0]), np.array([4.5, 5.5]))
    data[rows[0] : rows[1] + 1, cols[0] : cols[1] + 1] = 100  # the bed's own cells do not block its view
    return World((), (), (), (bed,)), OccupancyGrid(spec, data)


def test_line_of_sight_ignores_the_object_and_stops_at_walls() -> None:
    world, truth = _room()
    bed = world.objects[0]
    assert line_of_sight(truth, bed, 2.0, 8.0, 0.05)  # 2.5 m beyond its long side
    assert not line_of_sight(truth, bed, 7.0, 5.0, 0.05)  # behind the wall
    assert line_of_sight(truth, bed, 5.5, 9.5, 0.05)  # past the wall's end (it crosses x = 5 m at y = 8.9 m)
    assert not line_of_sight(truth, bed, 12.0, 5.0, 0.05)  # off the grid


def test_drawn_views_face_the_object_from_the_asked_distance() -> None:
    world, truth = _room()
    costmap = build_costmap(truth, CostmapConfig(inflation_radius_m=0.2))
    cfg = ViewSamplerConfig(min_distance_m=1.0, max_distance_m=2.0, heading_jitter_rad=0.0)
    rng = np.random.default_rng(3)
    bed = world.objects[0]
    for _ in range(20):
        view = draw_view(world, truth, costmap, 0, rng, cfg)
        assert view is not None
        distance = float(footprint_distance_m(bed, view.pose.x_m, view.pose.y_m))
        assert distance == pytest.approx(view.distance_m, abs=1e-6)
        assert 1.0 <= view.distance_m <= 2.0
        heading = math.atan2(5.0 - view.pose.y_m, 2.0 - view.pose.x_m)
        assert math.cos(heading - view.pose.yaw_rad) == pytest.approx(1.0)
        assert view.pose.x_m < 5.0 or view.pose.y_m > 8.0  # never behind the wall
