"""The oracle drives through the shared drive loop: one mark per contact, arrival stamped before the tick."""

from __future__ import annotations

import numpy as np
import pytest

from finder.agent.navigation import NavStep
from finder.baselines.oracle import OracleAgent
from finder.mapping.grid import OccupancyGrid
from finder.types import OdometryReading
from tests.finder.agent.fakes import KinematicRobot, RecordingNavigator
from tests.finder.baselines.helpers import NO_LOOK, SPEC


def make_oracle() -> tuple[OracleAgent, KinematicRobot]:
    robot = KinematicRobot()
    grid = OccupancyGrid(SPEC, np.zeros(SPEC.shape, dtype=np.int8))
    oracle = OracleAgent(robot, RecordingNavigator(), [("tv", (1.0, 0.0))], NO_LOOK, grid=grid)
    return oracle, robot


def test_a_contact_outlasting_one_back_off_leaves_one_mark() -> None:
    oracle, robot = make_oracle()
    n = NO_LOOK.drive.backup_ticks
    robot.sticky_bump_ticks = n + 1  # pressed when the first back-off ends: a second back-off, not a second bump
    for _ in range(5):  # 20 control ticks: 16 reversing, 4 driving
        oracle.step()
    assert robot.ticks == 20 and len(oracle.bumper_layer.marks) == 1
    assert robot.pose.x_m == pytest.approx(-2 * n * 0.01 + 4 * 0.03)  # 0.1 m/s back, 0.3 m/s ahead, 0.1 s ticks


def test_arrival_is_stamped_with_the_time_and_pose_read_before_the_tick() -> None:
    oracle, robot = make_oracle()
    statuses = [oracle.step() for _ in range(10)]
    assert oracle.remaining == [] and statuses[-1].done
    found = oracle.found[0]
    assert found.label == "tv" and found.stamp_s == pytest.approx((robot.ticks - 1) * 0.1)
    assert found.robot_pose.x_m == pytest.approx((robot.ticks - 1) * 0.03) and found.robot_pose.x_m > 0.8


def test_on_the_ground_truth_grid_a_contact_does_not_close_the_map(monkeypatch: pytest.MonkeyPatch) -> None:
    oracle, robot = make_oracle()
    seen: list[OccupancyGrid] = []
    step = oracle.navigator.step

    def recording_step(odom: OdometryReading, grid: OccupancyGrid, now_s: float) -> NavStep:
        seen.append(grid)
        return step(odom, grid, now_s)

    monkeypatch.setattr(oracle.navigator, "step", recording_step)
    robot.sticky_bump_ticks = 1
    for _ in range(5):
        oracle.step()
    assert len(oracle.bumper_layer.marks) == 1  # the contact is felt and backed off from ...
    assert seen and all(grid is oracle.grid for grid in seen)  # ... but planned on the true map as it is
