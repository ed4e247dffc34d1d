"""The row an episode returns: MSPL from l of every target, PPL from l of the targets found (no simulator)."""

from __future__ import annotations

import math

import pytest

from finder.types import Pose2D, StopReason
from twin.config_files import override
from twin.episode.config import EpisodeConfig
from twin.episode.run import EpisodeOutcome, episode_row
from twin.episode.scene import build_scene
from twin.evaluation.route import optimal_route

CONFIG = override(EpisodeConfig(), {"world.seed": 1, "task.seed": 0, "task.n_targets": 3})


def test_ppl_weighs_progress_by_l_of_the_found_targets_and_mspl_by_l_of_all() -> None:
    scene = build_scene(CONFIG)
    found = scene.targets[:1]
    start = (scene.start.x_m, scene.start.y_m)
    l_found = optimal_route(scene.world, scene.costmap, start, found, 1.0).length_m
    assert scene.route is not None and 0.0 < l_found <= scene.route.length_m
    assert scene.route_length_m(found) == l_found and scene.route_length_m(scene.targets) == scene.route.length_m
    path = [Pose2D(0.0, 0.0, 0.0), Pose2D(2.0 * l_found, 0.0, 0.0)]  # p = 2 l_found
    partial = episode_row(CONFIG, scene, EpisodeOutcome(found, (), (), StopReason.BUDGET, 10), path, 4.0, 1.0)
    assert partial.ppl == pytest.approx(1 / 3 * 0.5) and partial.mspl == 0.0 and not partial.success
    assert partial.progress == pytest.approx(1 / 3) and partial.optimal_length_m == scene.route.length_m
    l_all = scene.route.length_m
    path = [Pose2D(0.0, 0.0, 0.0), Pose2D(4.0 * l_all, 0.0, 0.0)]
    full = episode_row(CONFIG, scene, EpisodeOutcome(scene.targets, (), (), StopReason.ALL_FOUND, 10), path, 4.0, 1.0)
    assert full.success and full.mspl == pytest.approx(0.25) and full.ppl == pytest.approx(0.25)
    nothing = episode_row(CONFIG, scene, EpisodeOutcome((), (), (), StopReason.BUDGET, 10), path, 4.0, 1.0)
    assert nothing.ppl == 0.0 and nothing.mspl == 0.0
    unknown_l = build_scene(override(CONFIG, {"evaluation.compute_optimal": False}))
    row = episode_row(CONFIG, unknown_l, EpisodeOutcome(found, (), (), StopReason.BUDGET, 10), path, 4.0, 1.0)
    assert math.isnan(row.optimal_length_m) and math.isnan(row.ppl) and row.mspl == 0.0
