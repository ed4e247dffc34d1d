"""Dynamic-window controller: hand-built situations with known right answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from finder.errors import ConfigError
from finder.mapping.grid import OCCUPIED, GridSpec, OccupancyGrid
from finder.planning.costmap import Costmap, CostmapConfig, build_costmap
from finder.planning.dwa import DwaConfig, DynamicWindowController
from finder.types import Pose2D

SPEC = GridSpec.centered(10.0, 10.0, 0.05)


def _costmap(wall_x_m: float | None = None) -> Costmap:
    data = np.zeros(SPEC.shape, dtype=np.int8)
    if wall_x_m is not None:
        _, c = SPEC.world_to_cell(wall_x_m, 0.0)
        data[:, int(c)] = OCCUPIED
    return build_costmap(OccupancyGrid(SPEC, data), CostmapConfig(inflation_radius_m=0.0))


STRAIGHT = np.array([[0.0, 0.0], [4.0, 0.0]])


def test_straight_path_ahead_gives_a_forward_command_within_the_window() -> None:
    ctrl = DynamicWindowController()
    out = ctrl.compute(Pose2D(0.0, 0.0, 0.0), 0.2, 0.0, STRAIGHT, _costmap())
    c = ctrl.config
    assert out.admissible and not out.rotating_in_place
    # Accelerate: the fastest reachable speed is 0.2 + 0.5 * 0.1 = 0.25 m/s.
    assert out.command.linear_mps == pytest.approx(0.25)
    assert abs(out.command.angular_radps) <= 1e-9
    assert out.remaining_m == pytest.approx(4.0)
    assert out.command.linear_mps <= c.max_linear_mps


def test_speed_saturates_at_the_limit() -> None:
    out = DynamicWindowController().compute(Pose2D(0.0, 0.0, 0.0), 0.3, 0.0, STRAIGHT, _costmap())
    assert out.command.linear_mps == pytest.approx(0.3)


def test_goal_behind_rotates_in_place_toward_it() -> None:
    path = np.array([[0.0, 0.0], [-3.0, 0.1]])  # behind, slightly to the left
    out = DynamicWindowController().compute(Pose2D(0.0, 0.0, 0.0), 0.0, 0.0, path, _costmap())
    assert out.rotating_in_place
    assert out.command.linear_mps == 0.0
    # Turn left (the target is at +177 deg), limited by 1.5 rad/s^2 over 0.1 s.
    assert out.command.angular_radps == pytest.approx(0.15)


def test_rotation_in_place_brakes_the_forward_speed() -> None:
    path = np.array([[0.0, 0.0], [0.0, -3.0]])  # 90 deg to the right
    out = DynamicWindowController().compute(Pose2D(0.0, 0.0, 0.0), 0.3, 0.0, path, _costmap())
    assert out.rotating_in_place
    assert out.command.linear_mps == pytest.approx(0.25)  # 0.3 - 0.5 * 0.1
    assert out.command.angular_radps < 0.0


def test_wall_ahead_no_chosen_command_collides_within_the_horizon() -> None:
    ctrl = DynamicWindowController()
    costmap = _costmap(wall_x_m=0.5)  # wall 0.5 m ahead, path goes through it
    for v0 in (0.0, 0.1, 0.2, 0.3):
        out = ctrl.compute(Pose2D(0.0, 0.0, 0.0), v0, 0.0, STRAIGHT, costmap)
        x, y, _ = ctrl.rollout(
            Pose2D(0.0, 0.0, 0.0), np.array([out.command.linear_mps]), np.array([out.command.angular_radps])
        )
        if out.admissible:
            assert costmap.clearance_at_xy(x, y).min() > ctrl.config.robot_radius_m
        else:
            assert out.command.linear_mps == pytest.approx(max(0.0, v0 - 0.05))


def test_limits_hold_for_random_states() -> None:
    rng = np.random.default_rng(0)
    ctrl = DynamicWindowController()
    c = ctrl.config
    costmap = _costmap(wall_x_m=2.0)
    for _ in range(50):
        v0 = float(rng.uniform(0.0, 0.3))
        w0 = float(rng.uniform(-1.0, 1.0))
        pose = Pose2D(float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)), float(rng.uniform(-math.pi, math.pi)))
        out = ctrl.compute(pose, v0, w0, STRAIGHT, costmap)
        assert 0.0 <= out.command.linear_mps <= c.max_linear_mps + 1e-12
        assert abs(out.command.angular_radps) <= c.max_angular_radps + 1e-12
        assert abs(out.command.linear_mps - v0) <= c.max_linear_accel_mps2 * c.control_period_s + 1e-9
        assert abs(out.command.angular_radps - w0) <= c.max_angular_accel_radps2 * c.control_period_s + 1e-9


def test_rollout_of_a_pure_turn_is_a_circle() -> None:
    ctrl = DynamicWindowController(DwaConfig(horizon_s=math.pi, rollout_dt_s=math.pi / 10))
    x, y, yaw = ctrl.rollout(Pose2D(0.0, 0.0, 0.0), np.array([0.2]), np.array([1.0]))
    # Radius v / w = 0.2 m: after pi rad the robot is at (0, 0.4) heading backwards.
    assert x[0, -1] == pytest.approx(0.0, abs=1e-12)
    assert y[0, -1] == pytest.approx(0.4)
    assert yaw[0, -1] == pytest.approx(math.pi)


def test_config_rejects_non_positive_limits() -> None:
    with pytest.raises(ConfigError, match="max_linear_mps"):
        DwaConfig(max_linear_mps=0.0)


def test_a_robot_already_inside_the_collision_radius_moves_away_without_spinning_in_place() -> None:
    # Mapped 0.13 m from a wall (closer than robot_radius_m): the first rule rejected every rollout and
    # froze; the second let it turn in place there, which swept the Kinect's rear corners into the wall.
    ctrl = DynamicWindowController()
    costmap = _costmap(wall_x_m=0.3)
    pose = Pose2D(0.15, 0.0, 0.0)
    here = costmap.clearance_at_xy(np.array([0.15]), np.array([0.0]))[0]
    assert here < ctrl.config.robot_radius_m
    away = np.array([[0.15, 0.0], [-4.0, 0.0]])
    out = ctrl.compute(pose, 0.0, 0.0, away, costmap)
    assert out.admissible
    x, y, _ = ctrl.rollout(pose, np.array([out.command.linear_mps]), np.array([out.command.angular_radps]))
    assert costmap.clearance_at_xy(x[:, -1], y[:, -1])[0] > here  # it ends farther from the wall
    assert out.command.linear_mps < 0.0  # by backing up, not by a turn on the spot
    # Driving further into the wall stays inadmissible.
    into = np.array([[0.15, 0.0], [0.29, 0.0]])
    fwd = ctrl.compute(pose, 0.0, 0.0, into, costmap)
    x, y, _ = ctrl.rollout(pose, np.array([fwd.command.linear_mps]), np.array([fwd.command.angular_radps]))
    assert not fwd.admissible or costmap.clearance_at_xy(x, y).min() >= here - 1e-3


def test_the_collision_radius_admits_what_the_global_planner_inflation_admits() -> None:
    # A cell the planner treats as free (centre farther than the inflation radius) must be admissible here.
    inflation = CostmapConfig().inflation_radius_m
    clearance_of_free_cell = inflation + 0.005 - 0.5 * SPEC.resolution_m  # cell-centre distance - half a cell
    assert DwaConfig().robot_radius_m < clearance_of_free_cell
    assert DwaConfig().robot_radius_m > 0.176  # the Kobuki body


def _seen_up_to(x_seen_m: float) -> Costmap:
    """Known free for x < x_seen_m, never seen beyond (the Kinect has not looked there)."""
    data = np.zeros(SPEC.shape, dtype=np.int8)
    _, c = SPEC.world_to_cell(x_seen_m, 0.0)
    data[:, int(c) :] = -1
    return build_costmap(OccupancyGrid(SPEC, data), CostmapConfig(inflation_radius_m=0.0))


def test_the_body_does_not_drive_into_unseen_space_unless_told_unknown_is_free() -> None:
    pose = Pose2D(0.0, 0.0, 0.0)
    costmap = _seen_up_to(0.3)  # unseen 0.275 m ahead of the centre: 0.085 m beyond a 0.19 m radius
    careful = DynamicWindowController().compute(pose, 0.0, 0.0, STRAIGHT, costmap)
    x, _, _ = DynamicWindowController().rollout(pose, np.array([careful.command.linear_mps]),
                                                np.array([careful.command.angular_radps]))
    # Cells whose centre lies 0.19 m + half a cell before the unseen boundary at 0.3: x < 0.1.
    assert x.max() < 0.1  # the whole rollout keeps the radius from the unseen cells
    reckless = DynamicWindowController(DwaConfig(avoid_unseen=False)).compute(pose, 0.0, 0.0, STRAIGHT, costmap)
    assert reckless.command.linear_mps > careful.command.linear_mps  # the fastest start the window allows


def test_a_robot_standing_in_unseen_space_may_still_turn_in_place_to_look() -> None:
    costmap = _seen_up_to(-1.0)  # everything around the robot unseen
    behind = np.array([[0.0, 0.0], [-4.0, 0.0]])
    out = DynamicWindowController().compute(Pose2D(0.0, 0.0, 0.0), 0.0, 0.0, behind, costmap)
    assert out.admissible and out.rotating_in_place
    assert abs(out.command.angular_radps) > 0.1 and out.command.linear_mps == pytest.approx(0.0, abs=0.06)


def test_held_back_by_unseen_space_only_names_the_unseen_cell_in_the_way() -> None:
    # Seen floor all round except a patch of unseen cells at the left flank, its corner (0.1, 0.15)
    # 0.18 m from the centre, inside the 0.19 m radius: any forward motion gets closer to it.
    data = np.zeros(SPEC.shape, dtype=np.int8)
    r0, c0 = (int(v) for v in SPEC.world_to_cell(0.11, 0.16))
    data[r0 : r0 + 3, c0 : c0 + 3] = -1  # cells with centres x 0.125..0.225, y 0.175..0.275
    costmap = build_costmap(OccupancyGrid(SPEC, data), CostmapConfig(inflation_radius_m=0.0))
    pose = Pose2D(0.0, 0.0, 0.0)
    out = DynamicWindowController().compute(pose, 0.0, 0.0, STRAIGHT, costmap)
    assert out.command.linear_mps < 0.05  # it may not drive past the patch within its radius
    assert out.held_by_unseen_xy_m is not None
    x, y = out.held_by_unseen_xy_m
    assert 0.12 < x < 0.23 and 0.17 < y < 0.28  # a cell of the patch
    # Seen everywhere: nothing holds it. Unknown free: the patch does not either.
    assert DynamicWindowController().compute(pose, 0.0, 0.0, STRAIGHT, _costmap()).held_by_unseen_xy_m is None
    reckless = DynamicWindowController(DwaConfig(avoid_unseen=False)).compute(pose, 0.0, 0.0, STRAIGHT, costmap)
    assert reckless.held_by_unseen_xy_m is None and reckless.command.linear_mps > 0.04


def test_held_back_by_an_obstacle_is_not_held_by_unseen_space() -> None:
    # The unseen patch of the test above, and a wall 0.25 m ahead: the faster rollouts enter the
    # patch's margin but hit the wall anyway, so turning to look at the patch would not free them.
    data = np.zeros(SPEC.shape, dtype=np.int8)
    r0, c0 = (int(v) for v in SPEC.world_to_cell(0.11, 0.16))
    data[r0 : r0 + 3, c0 : c0 + 3] = -1
    _, c = SPEC.world_to_cell(0.25, 0.0)
    data[:, int(c)] = OCCUPIED
    costmap = build_costmap(OccupancyGrid(SPEC, data), CostmapConfig(inflation_radius_m=0.0))
    out = DynamicWindowController().compute(Pose2D(0.0, 0.0, 0.0), 0.0, 0.0, STRAIGHT, costmap)
    assert out.command.linear_mps < 0.05 and out.held_by_unseen_xy_m is None
