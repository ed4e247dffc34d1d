"""The found judge on hand-made cases: distance to an oriented footprint, reachable instances, visibility."""

from __future__ import annotations

import math

import pytest

from finder.types import Pose2D
from twin.evaluation.found import FoundJudge, footprint_distance_m
from worlds.model import ObjectPose, PlacedObject, World

# A 2 x 1 m sofa at (5, 5) turned 90 deg: its footprint spans x 4.5..5.5, y 4..6.
SOFA = PlacedObject("sofa_0", "sofa", "box", ObjectPose(5.0, 5.0, math.pi / 2), (2.0, 1.0, 0.8), "r0")
FAR_SOFA = PlacedObject("sofa_1", "sofa", "box", ObjectPose(20.0, 5.0, 0.0), (2.0, 1.0, 0.8), "r0")
WORLD = World((), (), (), (SOFA, FAR_SOFA))


def test_footprint_distance_by_hand() -> None:
    assert float(footprint_distance_m(SOFA, 5.0, 5.0)) == 0.0
    assert float(footprint_distance_m(SOFA, 6.5, 5.0)) == pytest.approx(1.0)  # 1 m right of the long side
    assert float(footprint_distance_m(SOFA, 5.0, 7.0)) == pytest.approx(1.0)  # 1 m beyond the short end
    assert float(footprint_distance_m(SOFA, 6.5, 7.0)) == pytest.approx(math.sqrt(2.0))  # off the corner


def test_judge_counts_reachable_instances_within_the_success_distance() -> None:
    judge = FoundJudge(WORLD, {"sofa": (0,)}, 1.0)  # the far sofa is not reachable
    assert judge.is_found("sofa", Pose2D(6.5, 5.0, 0.0))
    assert not judge.is_found("sofa", Pose2D(6.6, 5.0, 0.0))
    assert not judge.is_found("sofa", Pose2D(20.0, 4.0, 0.0))  # beside the unreachable one
    assert not judge.is_found("tv", Pose2D(5.0, 5.0, 0.0))
    assert judge.is_found("sofa", Pose2D(6.5, 5.0, 0.0), visible={"sofa_0"})
    assert not judge.is_found("sofa", Pose2D(6.5, 5.0, 0.0), visible={"sofa_1"})
