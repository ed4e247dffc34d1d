"""The TurtleBot2 footprint profile: hand-computed radii, and every config that uses one agrees with it."""

from __future__ import annotations

import pytest

from finder.agent.navigation import BumperLayerConfig, turtlebot2_navigation
from finder.errors import ConfigError
from finder.footprint import TURTLEBOT2, TurtleBot2Footprint
from finder.mapping.occupancy import OccupancyConfig
from finder.planning.costmap import CostmapConfig
from finder.planning.dwa import DwaConfig
from twin.episode.config import EpisodeConfig
from worlds.furnish import FurnishConfig


def test_derived_radii_are_the_measured_ones_plus_their_margins_to_the_millimetre() -> None:
    fp = TurtleBot2Footprint()
    assert (fp.body_radius_m, fp.kinect_sweep_radius_m) == (0.176, 0.207)
    # Exact floats: the literals the configs held before the profile, so episodes stay bit-identical.
    assert fp.map_footprint_radius_m == 0.18  # 0.176 + 0.004
    assert fp.furnishing_clearance_m == 0.18  # the same body disc
    assert fp.body_controller_radius_m == 0.19  # 0.176 + 0.014
    assert fp.body_planner_inflation_m == 0.22  # 0.176 + 0.044 (0.21999999999999997 unrounded)
    assert fp.bumper_contact_m == 0.22  # 0.176 + 0.044
    assert fp.controller_radius_m == 0.21  # 0.207 + 0.003
    assert fp.planner_inflation_m == 0.25  # 0.207 + 0.043
    assert fp.start_clearance_m == 0.35  # 0.25 + 0.1
    assert fp.endpoint_inflation_m == 0.3  # 0.25 + 0.05


def test_the_kinect_family_clears_the_sweep_and_the_body_family_the_body() -> None:
    fp = TURTLEBOT2
    assert fp.body_radius_m < fp.map_footprint_radius_m < fp.body_controller_radius_m < fp.body_planner_inflation_m
    assert fp.kinect_sweep_radius_m < fp.controller_radius_m < fp.planner_inflation_m
    # The controller must admit what the planner plans: its disc is inside the planner's inflation.
    assert fp.controller_radius_m < fp.planner_inflation_m and fp.body_controller_radius_m < fp.body_planner_inflation_m


def test_a_changed_margin_moves_only_what_is_derived_from_it() -> None:
    fp = TurtleBot2Footprint(planner_margin_m=0.093)
    assert fp.planner_inflation_m == 0.3  # 0.207 + 0.093
    assert fp.start_clearance_m == 0.4 and fp.endpoint_inflation_m == 0.35
    assert fp.controller_radius_m == 0.21 and fp.body_planner_inflation_m == 0.22


def test_configs_default_to_the_profile() -> None:
    assert CostmapConfig().inflation_radius_m == TURTLEBOT2.body_planner_inflation_m
    assert DwaConfig().robot_radius_m == TURTLEBOT2.body_controller_radius_m
    assert OccupancyConfig().robot_radius_m == TURTLEBOT2.map_footprint_radius_m
    assert BumperLayerConfig().contact_ahead_m == TURTLEBOT2.bumper_contact_m
    nav = turtlebot2_navigation()
    assert nav.costmap.inflation_radius_m == TURTLEBOT2.planner_inflation_m
    assert nav.dwa.robot_radius_m == TURTLEBOT2.controller_radius_m
    episode = EpisodeConfig()
    assert episode.task.start_clearance_m == TURTLEBOT2.start_clearance_m
    assert FurnishConfig().robot_radius_m == TURTLEBOT2.furnishing_clearance_m


def test_invalid_profiles_are_refused() -> None:
    with pytest.raises(ConfigError):
        TurtleBot2Footprint(body_radius_m=0.25)  # wider than the Kinect's sweep
    with pytest.raises(ConfigError):
        TurtleBot2Footprint(body_radius_m=0.0)
    with pytest.raises(ConfigError):
        TurtleBot2Footprint(controller_margin_m=-0.01)
