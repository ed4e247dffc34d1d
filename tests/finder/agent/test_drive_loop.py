"""The shared drive loop on the kinematic fake robot: when a press is a bump, how long the back-off lasts."""

from __future__ import annotations

import pytest

from finder.agent.drive import DriveConfig, DriveLoop, DriveTick
from finder.agent.navigation import NavPhase, NavStep
from finder.errors import ConfigError
from finder.types import OdometryReading, VelocityCommand
from tests.finder.agent.fakes import KinematicRobot, RecordingNavigator, frontier
from tests.finder.agent.test_agent_logic import make_agent

FORWARD = VelocityCommand(0.3, 0.0)
N = DriveConfig().backup_ticks  # 8


class Forward:
    """A command source that always drives straight ahead; counts its calls."""

    def __init__(self) -> None:
        self.calls = 0

    def __call__(self, odom: OdometryReading, now_s: float) -> NavStep:
        self.calls += 1
        return NavStep(NavPhase.ACTIVE, FORWARD)


def run(loop: DriveLoop, source: Forward, n_ticks: int) -> list[DriveTick]:
    return [loop.tick(source) for _ in range(n_ticks)]


def test_defaults_are_the_agents_back_off() -> None:
    assert (DriveConfig().backup_ticks, DriveConfig().backup_mps) == (8, 0.1)
    with pytest.raises(ConfigError):
        DriveConfig(backup_ticks=0)
    with pytest.raises(ConfigError):
        DriveConfig(backup_mps=-0.1)


def test_without_contact_the_source_drives_every_tick() -> None:
    robot, source = KinematicRobot(), Forward()
    ticks = run(DriveLoop(robot), source, 5)
    assert source.calls == 5 and robot.ticks == 5
    assert all(t.nav is not None and t.nav.command == FORWARD and not t.bumped and not t.backing_off for t in ticks)
    assert [t.stamp_s for t in ticks] == pytest.approx([0.0, 0.1, 0.2, 0.3, 0.4])  # read before the tick
    assert robot.pose.x_m == pytest.approx(5 * 0.3 * 0.1)


def test_a_bump_mid_drive_reverses_for_exactly_backup_ticks_then_hands_back() -> None:
    robot, source = KinematicRobot(), Forward()
    loop = DriveLoop(robot)
    run(loop, source, 3)  # x = 3 * 0.03 = 0.09 m
    robot.bump_next = True
    ticks = run(loop, source, N + 2)
    bump = ticks[0]
    assert bump.bumped and bump.nav is None
    assert bump.mark_xy_m == pytest.approx((0.09 + 0.22, 0.0))  # contact_ahead_m ahead of the centre
    assert [t.backing_off for t in ticks] == [True] * N + [False, False]
    assert [t.backoff_ended for t in ticks] == [False] * (N - 1) + [True, False, False]
    assert [t.bumped for t in ticks] == [True] + [False] * (N + 1)
    assert source.calls == 3 + 2  # never asked while backing off
    # 8 ticks at -0.1 m/s then 2 at +0.3 m/s: 0.09 - 0.08 + 0.06 = 0.07 m
    assert robot.pose.x_m == pytest.approx(0.07)
    assert len(loop.bumper_layer.marks) == 1 and loop.bumper_layer.marks[0] == pytest.approx((0.31, 0.0))


def test_a_contact_lasting_through_the_back_off_counts_once() -> None:
    robot, source = KinematicRobot(), Forward()
    loop = DriveLoop(robot)
    robot.sticky_bump_ticks = N  # pressed at readings 0..7: exactly one back-off
    ticks = run(loop, source, N + 1)
    assert [t.bumped for t in ticks] == [True] + [False] * N
    assert [t.backing_off for t in ticks] == [True] * N + [False]
    assert len(loop.bumper_layer.marks) == 1


def test_a_contact_outlasting_the_back_off_backs_off_again_without_a_second_mark() -> None:
    robot, source = KinematicRobot(), Forward()
    loop = DriveLoop(robot)
    robot.sticky_bump_ticks = N + 1  # still pressed when the first back-off ends
    ticks = run(loop, source, 2 * N + 1)
    assert [t.backing_off for t in ticks] == [True] * (2 * N) + [False]
    assert [i for i, t in enumerate(ticks) if t.backoff_ended] == [N - 1, 2 * N - 1]
    assert sum(t.bumped for t in ticks) == 1 and len(loop.bumper_layer.marks) == 1


def test_a_press_after_a_release_is_a_new_bump() -> None:
    robot, source = KinematicRobot(), Forward()
    loop = DriveLoop(robot)
    robot.bump_next = True
    first = run(loop, source, N + 1)  # back-off, then one tick driving (released)
    robot.bump_next = True
    second = run(loop, source, 1)
    assert first[0].bumped and first[-1].nav is not None and second[0].bumped
    assert len(loop.bumper_layer.marks) == 2


def test_a_press_while_backing_off_is_ignored() -> None:
    robot, source = KinematicRobot(), Forward()
    loop = DriveLoop(robot)
    robot.bump_next = True
    ticks = run(loop, source, 3)
    robot.bump_next = True  # a new press during the back-off: neither a mark nor a longer back-off
    ticks += run(loop, source, N - 1)
    assert [t.backing_off for t in ticks] == [True] * N + [False, False]
    assert sum(t.bumped for t in ticks) == 1


def test_the_agent_clears_its_goal_on_a_bump_and_replans_when_the_back_off_ends() -> None:
    agent, robot, _, nav = make_agent([frontier(-3.0, 1.0, 0.7)])
    agent.step()  # 4 control ticks toward (-3, 1)
    assert nav.goals == [(-3.0, 1.0)] and nav.goal == (-3.0, 1.0)
    robot.sticky_bump_ticks = 1  # pressed at the decision's reading and the first control tick's
    agent.step()  # the bump tick and 3 more of the 8 reversing ticks
    assert nav.goal is None and agent.goal is not None
    agent.step()  # the last 4 reversing ticks: the goal is re-sent on the last one
    assert nav.goals == [(-3.0, 1.0), (-3.0, 1.0)] and nav.goal == (-3.0, 1.0)
    assert robot.ticks == 12 and len(agent.bumper_layer.marks) == 1


def test_a_recording_navigator_is_a_command_source() -> None:
    robot, nav = KinematicRobot(), RecordingNavigator()
    loop = DriveLoop(robot)
    grid = make_agent([])[2].occupancy_grid()
    nav.set_goal((1.0, 0.0))
    out = loop.tick(lambda odom, now_s: nav.step(odom, grid, now_s))
    assert out.nav is not None and out.nav.phase is NavPhase.ACTIVE and out.nav.command == VelocityCommand(0.3, 0.0)
