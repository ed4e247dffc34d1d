"""End-to-end smoke episode: a small house, two targets, a short budget, a 160x120 Kinect, TinyRenderer."""

from __future__ import annotations

import dataclasses
import math

import pytest

from tests.small_house import small_episode
from twin.config_files import override
from twin.episode.config import EpisodeConfig
from twin.episode.run import run_episode
from twin.evaluation.row import EpisodeRow
from twin.sim.kinect_config import KinectConfig

pytestmark = pytest.mark.slow

CONFIG = small_episode({"world.seed": 1, "task.seed": 0, "task.n_targets": 2, "task.max_decision_steps": 60})


def _check(row: EpisodeRow) -> None:
    assert len(row.targets) == 2 and len(set(row.targets)) == 2
    assert set(row.found) <= set(row.targets) and set(row.false_claims) <= set(row.targets)
    assert row.progress == len(row.found) / 2 and row.success == (len(row.found) == 2)
    assert 1 <= row.decision_steps <= 60
    assert row.stop_reason is not None and not row.failed
    assert row.sim_time_s == pytest.approx(row.decision_steps * 0.4, abs=0.41)
    assert row.path_length_m > 0.0
    assert 0.0 < row.optimal_length_m < math.inf
    assert 0.0 <= row.mspl <= 1.0 and (row.mspl > 0.0) == row.success
    assert 0.0 <= row.ppl <= 1.0


def test_smoke_episode_is_well_formed_and_deterministic() -> None:
    first = run_episode(CONFIG)
    _check(first)
    second = run_episode(CONFIG)
    same = dataclasses.replace(second, wall_time_s=first.wall_time_s)
    assert same == first


def test_the_oracle_uses_the_success_rim_when_no_instance_is_reachable_well_inside_it() -> None:
    """Regression (shuffled house 21): the chair is reachable only within 1.0 m, not within the
    0.6 m approach region; the oracle's route raised instead of taking the rim."""
    config = override(EpisodeConfig(), {
        "world.seed": 21, "task.seed": 0, "method.name": "oracle", "task.max_decision_steps": 3,
        "robot.turtlebot.kinect": KinectConfig(width_px=160, height_px=120), "world.generator.layout": "shuffled",
    })
    result = run_episode(config)
    assert "chair" in result.targets and result.decision_steps == 3
