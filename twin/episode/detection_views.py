"""Run a detector on views of held-out houses and judge it against the segmentation (the detection benchmark).

For each house: the episode's scene (real furniture), the robot placed at each drawn view
(:mod:`twin.evaluation.views`), one Kinect capture, the detector on its RGB-D frame, and the
judgement of :mod:`twin.evaluation.detection`. Every judged frame is one :class:`JudgedView`,
written as a JSON line by :func:`view_record` (what ``benchmarks/fit_detector_model.py`` fits the
calibrated detector from).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from finder.errors import ConfigError
from finder.perception.detector import Detector
from finder.types import Pose2D
from twin.episode.config import EpisodeConfig
from twin.episode.scene import build_scene, spawn_scene
from twin.evaluation.detection import (
    FrameJudgement,
    MatchedDetection,
    ScoredBox,
    VisibleInstance,
    judge_frame,
    scored_boxes,
    visible_instances,
)
from twin.evaluation.views import ViewSamplerConfig, draw_views
from twin.sim.segmentation import instance_masks
from twin.sim.simulation import Simulation


@dataclass(frozen=True)
class JudgedView:
    world_seed: int
    view_index: int
    pose: Pose2D
    drawn_category: str
    judgement: FrameJudgement
    rgb: NDArray[np.uint8]


def judge_views(
    config: EpisodeConfig, world_seeds: Sequence[int], views_per_house: int, categories: Sequence[str],
    make_detector: Callable[[], Detector], seed: int = 0, sampler: ViewSamplerConfig | None = None,
) -> Iterator[JudgedView]:
    """Judged views of every house in ``world_seeds`` (``config``'s world seed replaced by each)."""
    if config.world.assets == "primitive":
        raise ConfigError("the detection benchmark needs real furniture (assets 'sh3d' or 'auto'): a COCO detector "
                          "cannot see primitive boxes")
    detector = make_detector()
    # The scene's episode is not used (views depend on the world alone): one target from any category, no route.
    config = replace(config, evaluation=replace(config.evaluation, compute_optimal=False),
                     task=replace(config.task, n_targets=1, targets=None, target_pool=None))
    for world_seed in world_seeds:
        cfg = replace(config, world=replace(config.world, seed=world_seed))
        try:
            scene = build_scene(cfg)
        except ConfigError as error:
            raise ConfigError(f"house {world_seed}: {error}") from error
        if scene.catalog.has_real_assets is False:
            raise ConfigError("no real furniture models are installed (Debian package sweethome3d-furniture)")
        rng = np.random.default_rng([seed, world_seed])
        views = list(draw_views(scene.world, scene.truth, scene.costmap, categories, views_per_house, rng, sampler))
        with Simulation(cfg.robot.sim) as sim:
            spawned = spawn_scene(sim, scene, cfg, segmentation=True)
            for k, view in enumerate(views):
                spawned.robot.reset(view.pose)
                capture = spawned.robot.capture_with_truth()
                masks = instance_masks(capture.body_ids, spawned.spawned.objects_by_body)
                instances = visible_instances({str(i): m for i, m in masks.items()}, capture.frame.depth_m)
                judged = judge_frame(instances, scored_boxes(detector.detect(capture.frame)))
                category = scene.world.objects[view.object_index].category
                yield JudgedView(world_seed, k, view.pose, category, judged, capture.frame.rgb)


def view_record(view: JudgedView) -> dict[str, Any]:
    """One JSON-able line: the view, its visible instances and its judged detections."""
    j = view.judgement
    return {
        "world_seed": view.world_seed, "view": view.view_index, "drawn": view.drawn_category,
        "pose": [round(view.pose.x_m, 4), round(view.pose.y_m, 4), round(view.pose.yaw_rad, 5)],
        "instances": [
            {"id": i.instance_id, "category": i.category, "box": list(i.box_xyxy_px),
             "area": round(i.area_fraction, 6),
             "distance_m": None if np.isnan(i.distance_m) else round(i.distance_m, 4)}
            for i in j.instances
        ],
        "detections": [
            {"label": m.detection.label, "score": round(m.detection.score, 4), "box": list(m.detection.box_xyxy_px),
             "instance": m.instance_id, "true": m.true_category, "iou": round(m.iou, 4)}
            for m in j.detections
        ],
    }


def judgement_from_record(record: dict[str, Any]) -> FrameJudgement:
    """The :class:`FrameJudgement` a :func:`view_record` line holds."""
    instances = tuple(
        VisibleInstance(i["id"], i["category"], _box(i["box"]), float(i["area"]),
                        float("nan") if i["distance_m"] is None else float(i["distance_m"]))
        for i in record["instances"]
    )
    detections = tuple(
        MatchedDetection(ScoredBox(d["label"], float(d["score"]), _box(d["box"])), d["instance"], d["true"],
                         float(d["iou"]))
        for d in record["detections"]
    )
    return FrameJudgement(instances, detections)


def _box(values: Sequence[int]) -> tuple[int, int, int, int]:
    u0, v0, u1, v1 = (int(v) for v in values)
    return (u0, v0, u1, v1)
