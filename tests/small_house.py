"""The small house (3-4 rooms, 40-70 m2) of the tests that run whole episodes: cheap to build and to search."""

from __future__ import annotations

from typing import Any

from twin.config_files import override
from twin.episode.config import EpisodeConfig
from twin.sim.kinect_config import KinectConfig
from worlds.floorplan import FloorPlanConfig
from worlds.generator import GeneratorConfig

SMALL_HOUSE = GeneratorConfig(floor_plan=FloorPlanConfig(min_rooms=3, max_rooms=4, min_area_m2=40, max_area_m2=70))


def small_episode(changes: dict[str, Any], kinect_px: tuple[int, int] = (160, 120)) -> EpisodeConfig:
    """An episode in the small house with a small Kinect, and ``changes`` (dotted config paths)."""
    kinect = KinectConfig(width_px=kinect_px[0], height_px=kinect_px[1])
    return override(EpisodeConfig(), {"world.generator": SMALL_HOUSE, "robot.turtlebot.kinect": kinect, **changes})
