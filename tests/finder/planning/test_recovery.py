"""Recovery state machine fed with synthetic odometry."""

from __future__ import annotations

import math

import pytest

from finder.planning.recovery import RecoveryConfig, RecoveryMachine, RecoveryMode
from finder.types import OdometryReading, Pose2D


def _odom(t: float, x: float = 0.0, yaw: float = 0.0, bump: bool = False) -> OdometryReading:
    return OdometryReading(t, Pose2D(x, 0.0, yaw), 0.0, 0.0, bump)


def test_progress_keeps_the_controller_in_charge() -> None:
    m = RecoveryMachine(RecoveryConfig(stuck_timeout_s=2.0))
    for k in range(100):  # 10 s, remaining length falling 0.02 m per tick
        out = m.update(_odom(0.1 * k), 5.0 - 0.02 * k, 0.1 * k)
        assert out.mode is RecoveryMode.NONE and out.command is None


def test_driving_on_while_the_path_is_replanned_at_every_map_update_is_progress() -> None:
    # Each replan rebases the remaining length (here longer every time: the map grows obstacles),
    # so it never shortens by 0.1 m; the robot covering 0.3 m/s is still progress.
    m = RecoveryMachine(RecoveryConfig(stuck_timeout_s=2.0))
    for k in range(100):  # 10 s
        if k % 3 == 0:
            m.rebase()
        out = m.update(_odom(0.1 * k, x=0.03 * k), 5.0 + 0.01 * k, 0.1 * k)
        assert out.mode is RecoveryMode.NONE and out.command is None


def test_replans_without_moving_are_not_progress() -> None:
    m = RecoveryMachine(RecoveryConfig(stuck_timeout_s=2.0))
    modes = set()
    for k in range(30):
        if k % 3 == 0:
            m.rebase()
        modes.add(m.update(_odom(0.1 * k, x=0.005 * (k % 2)), 5.0 - 0.05 * (k % 3), 0.1 * k).mode)
    assert RecoveryMode.CLEAR in modes


def test_no_progress_runs_clear_then_rotate_then_back_up_then_gives_up() -> None:
    cfg = RecoveryConfig(stuck_timeout_s=2.0, max_recoveries=3, rotate_rad=1.0, back_up_m=0.2)
    m = RecoveryMachine(cfg)
    t, yaw, x = 0.0, 0.0, 0.0
    modes: list[RecoveryMode] = []
    gave_up_at = None
    while t < 60.0:
        out = m.update(_odom(t, x, yaw), 5.0, t)
        if out.gave_up:
            gave_up_at = t
            break
        if out.mode is not RecoveryMode.NONE and (not modes or modes[-1] is not out.mode):
            modes.append(out.mode)
        if out.command is not None:  # integrate what the machine commands
            yaw += out.command.angular_radps * 0.1
            x += out.command.linear_mps * 0.1
        t += 0.1
    assert modes == [RecoveryMode.CLEAR, RecoveryMode.ROTATE, RecoveryMode.BACK_UP]
    assert x < -0.19  # it really backed up
    # Stuck 2 s before each behaviour, the rotate takes 1.25 s, back-up 2 s: gave up after ~11 s.
    assert gave_up_at is not None and 9.0 < gave_up_at < 13.0


def test_clear_requests_the_mapper_and_a_replan() -> None:
    m = RecoveryMachine(RecoveryConfig(stuck_timeout_s=1.0))
    m.update(_odom(0.0), 3.0, 0.0)
    out = m.update(_odom(1.5), 3.0, 1.5)
    assert out.mode is RecoveryMode.CLEAR and out.request_clear and out.request_replan


def test_bumper_backs_up_at_once() -> None:
    m = RecoveryMachine()
    out = m.update(_odom(0.0, bump=True), 3.0, 0.0)
    assert out.mode is RecoveryMode.BACK_UP
    assert out.command is not None and out.command.linear_mps < 0.0


def test_progress_after_a_recovery_resets_the_count() -> None:
    m = RecoveryMachine(RecoveryConfig(stuck_timeout_s=1.0, max_recoveries=1))
    m.update(_odom(0.0), 3.0, 0.0)
    assert m.update(_odom(1.5), 3.0, 1.5).mode is RecoveryMode.CLEAR
    assert m.attempts == 1
    m.update(_odom(1.6), 2.5, 1.6)
    m.update(_odom(1.7), 2.3, 1.7)
    assert m.attempts == 0


def test_a_back_up_first_faces_the_trouble_then_backs_away_from_it() -> None:
    cfg = RecoveryConfig(stuck_timeout_s=1.0, back_up_m=0.3, sequence=(RecoveryMode.BACK_UP,))
    m = RecoveryMachine(cfg)
    t, yaw, x, y = 0.0, 0.0, 0.0, 0.0
    yaws_while_reversing: list[float] = []
    while t < 20.0:
        odom = OdometryReading(t, Pose2D(x, y, yaw), 0.0, 0.0, False)
        out = m.update(odom, 5.0, t, look_at=lambda: math.pi / 2)  # unseen space to the left
        if out.mode is RecoveryMode.NONE and yaws_while_reversing:
            break
        if out.command is not None:
            if out.command.linear_mps < 0.0:
                yaws_while_reversing.append(yaw)
            yaw += out.command.angular_radps * 0.1
            x += out.command.linear_mps * 0.1 * math.cos(yaw)
            y += out.command.linear_mps * 0.1 * math.sin(yaw)
        t += 0.1
    assert yaws_while_reversing and min(yaws_while_reversing) > math.pi / 2 - 0.15  # faced it first
    assert y < -0.28  # then backed 0.3 m away from it, straight
    assert abs(x) < 0.05


def test_held_back_by_unseen_space_it_turns_to_look_soon_and_twice_at_most_between_progress() -> None:
    m = RecoveryMachine(RecoveryConfig(stuck_timeout_s=3.0, look_after_s=1.0, max_looks=2))
    t, yaw = 0.0, 0.0
    looks: list[list[float]] = []  # [start time, yaw when it ended]
    modes: set[RecoveryMode] = set()
    while t < 6.0:
        out = m.update(_odom(t, yaw=yaw), 5.0, t, held_bearing_rad=1.0)  # unseen space 1 rad to the left
        if out.mode is RecoveryMode.LOOK:
            if not looks or len(looks[-1]) == 2:
                looks.append([t])
            if out.command is not None and out.command.angular_radps == 0.0:  # the look's last tick
                looks[-1].append(yaw)
        modes.add(out.mode)
        if out.command is not None:
            yaw += out.command.angular_radps * 0.1
        t += 0.1
    # held 1 s -> a 1 rad turn at 0.8 rad/s -> held 1 s again -> a look facing it already -> no more
    assert modes == {RecoveryMode.NONE, RecoveryMode.LOOK} and len(looks) == 2
    assert looks[0][0] == pytest.approx(1.0, abs=0.11) and abs(looks[0][1] - 1.0) < 0.15
    assert m.attempts == 0  # looks are not among the bounded recoveries
    while t < 8.0:  # still no progress: the stall timer (3 s after the last look) starts the sequence
        out = m.update(_odom(t, yaw=yaw), 5.0, t, held_bearing_rad=1.0)
        modes.add(out.mode)
        t += 0.1
    assert RecoveryMode.CLEAR in modes and m.attempts == 1
