"""The agent's decision logic on a kinematic fake robot with stub maps and a scripted detector."""

from __future__ import annotations

import math

import numpy as np
import pytest

from finder.agent.frontier_selection import FrontierSelector, NearestFrontierScorer, UnifiedValueScorer
from finder.agent.search import FinderAgent, choose_target
from finder.agent.state import AgentConfig, AgentPhase
from finder.errors import ConfigError
from finder.perception.tracking import TargetTracker
from finder.perception.waypoints import TargetWaypoint
from finder.types import Pose2D, StopReason
from tests.finder.agent.fakes import (
    KinematicRobot,
    RecordingNavigator,
    ScriptedDetector,
    StubMaps,
    ZeroScorer,
    frontier,
)


def make_agent(  # type: ignore[no-untyped-def]
    frontiers: list, script=lambda i: (), wall_m: float = 3.0, look_rad: float = 0.0, unreachable=(), scorer=None,
    targets=("tv",),
) -> tuple[FinderAgent, KinematicRobot, StubMaps, RecordingNavigator]:
    robot = KinematicRobot(wall_depth_m=wall_m)
    maps = StubMaps(frontiers)
    nav = RecordingNavigator(unreachable)
    agent = FinderAgent(
        robot, ScriptedDetector(script), ZeroScorer(), maps, nav,  # type: ignore[arg-type]
        FrontierSelector(scorer or UnifiedValueScorer()), targets, AgentConfig(look_around_rad=look_rad),
    )
    return agent, robot, maps, nav


def test_ticks_per_decision_checks_divisibility() -> None:
    assert AgentConfig(decision_hz=2.5).ticks_per_decision(0.1) == 4
    with pytest.raises(ConfigError):
        AgentConfig(decision_hz=3.0).ticks_per_decision(0.1)


def test_initial_look_around_turns_in_place_once() -> None:
    agent, _robot, _, nav = make_agent([frontier(3.0, 0.0, 0.5)], look_rad=2 * math.pi)
    phases = [agent.step().phase for _ in range(20)]
    n_look = phases.count(AgentPhase.LOOK_AROUND)
    # 2 pi at 1 rad/s = 6.3 s = 16 decisions of 0.4 s (the last one completes the turn)
    assert n_look == 15 and phases[15] is AgentPhase.TO_FRONTIER
    assert nav.goals[0] == (3.0, 0.0)


def test_best_frontier_is_the_goal_without_targets() -> None:
    agent, _, _, nav = make_agent([frontier(2.0, 2.0, 0.1), frontier(-3.0, 1.0, 0.7), frontier(4.0, 0.0, 0.3)])
    status = agent.step()
    assert status.phase is AgentPhase.TO_FRONTIER and nav.goals == [(-3.0, 1.0)]
    assert status.goal is not None and status.goal.xy_m == (-3.0, 1.0)


def test_nearest_frontier_baseline_is_a_configuration() -> None:
    agent, _, _, nav = make_agent(
        [frontier(2.0, 2.0, 0.1), frontier(-3.0, 1.0, 0.7), frontier(1.0, 0.5, 0.0)], scorer=NearestFrontierScorer()
    )
    agent.step()
    assert nav.goals == [(1.0, 0.5)]


def test_a_failed_frontier_is_blacklisted_and_the_next_one_tried() -> None:
    agent, _, _, nav = make_agent([frontier(-3.0, 1.0, 0.7), frontier(4.0, 0.0, 0.3)], unreachable=[(-3.0, 1.0)])
    agent.step()
    agent.step()
    assert nav.goals == [(-3.0, 1.0), (4.0, 0.0)]
    assert agent.selector.blacklist == ((-3.0, 1.0),)


def test_no_frontier_and_no_target_stops() -> None:
    agent, _, _, _ = make_agent([])
    status = agent.step()
    assert status.done and status.stop_reason is StopReason.NO_FRONTIER
    assert agent.step().done


def test_a_seen_target_becomes_the_goal_and_is_found_within_epsilon() -> None:
    # The target is seen 3 m ahead in the first two frames only (confirmation), then approached.
    agent, _robot, maps, nav = make_agent([frontier(6.0, 0.0, 0.9)], script=lambda i: ("tv",) if i < 2 else ())
    first = agent.step()
    assert first.phase is AgentPhase.TO_FRONTIER  # one sighting is not yet a confirmed track
    second = agent.step()
    assert second.phase is AgentPhase.TO_TARGET and second.goal is not None and second.goal.label == "tv"
    assert second.goal.xy_m[0] == pytest.approx(3.0, abs=0.3) and abs(second.goal.xy_m[1]) < 0.3
    # the frontier is a goal to reach, the target's waypoint one to come within reach of
    assert nav.within == [0.0, pytest.approx(0.95)]  # epsilon (1 m) less the approach margin
    third = agent.step()  # the same target kept: its latest estimate is sent again, to judge reach by
    assert third.phase is AgentPhase.TO_TARGET and nav.goals[-1] == second.goal.xy_m and len(nav.goals) == 3
    for _ in range(40):
        status = agent.step()
        if status.done:
            break
    assert status.done and status.stop_reason is StopReason.ALL_FOUND
    assert maps.dropped == ["tv"] and agent.remaining == []
    assert agent.found[0].label == "tv"
    # found as soon as it came within epsilon = 1 m, i.e. about 2 m from the start
    assert 1.9 <= agent.found[0].robot_pose.x_m <= 2.3


def test_close_detections_do_not_make_waypoints_but_count_as_found() -> None:
    agent, _, maps, _ = make_agent([frontier(-4.0, 0.0, 0.9)], wall_m=0.8, script=lambda i: ("tv",))
    agent.step()
    assert agent.tracker.tracks("tv") == []  # closer than 1 m: no waypoint update
    status = agent.step()
    assert status.found_now == ("tv",) and status.done and maps.dropped == ["tv"]


def test_a_target_nearer_than_the_depth_range_counts_as_found_when_its_rays_meet_the_floor() -> None:
    """No depth at all (the wall is nearer than the camera's 0.4 m): the detection's lower rows look at
    the floor within range, so the object stands in front of the minimum range, within epsilon."""
    agent, _, maps, _ = make_agent([frontier(-4.0, 0.0, 0.9)], wall_m=0.0, script=lambda i: ("tv",))
    agent.step()
    status = agent.step()
    assert status.found_now == ("tv",) and maps.dropped == ["tv"] and agent.tracker.tracks() == []


def test_a_target_without_depth_above_the_horizon_is_not_found() -> None:
    """The same blind frame, the mask above the horizon: too near and too far look alike, so nothing is
    declared."""
    agent, _, maps, _ = make_agent([frontier(-4.0, 0.0, 0.9)], wall_m=0.0, script=lambda i: ("tv",))
    high = np.zeros((24, 32), dtype=bool)
    high[2:10, 12:20] = True
    agent.detector = ScriptedDetector(lambda i: ("tv",), mask=high)
    for _ in range(3):
        status = agent.step()
    assert status.found_now == () and maps.dropped == []


def test_non_targets_and_low_scores_are_ignored() -> None:
    agent, _, _, _ = make_agent([frontier(-4.0, 0.0, 0.9)], script=lambda i: ("chair",))
    for _ in range(3):
        status = agent.step()
    assert status.phase is AgentPhase.TO_FRONTIER and agent.tracker.tracks() == []


def test_one_target_found_leaves_the_others_in_the_list() -> None:
    agent, _, maps, _ = make_agent([frontier(-4.0, 0.0, 0.9)], wall_m=0.8, script=lambda i: ("tv",),
                                   targets=("tv", "bed"))
    agent.step()
    status = agent.step()
    assert status.remaining == ("bed",) and not status.done and maps.targets == ("bed",)


def test_choose_target_prefers_the_nearest_confirmed_track() -> None:
    tracker = TargetTracker()
    for x in (5.0, 2.0, 8.0):
        for t in (0.0, 1.0):
            tracker.update([TargetWaypoint("tv", 0.9, np.array([x, 0.0, 0.5]), x, (0, 0), t)])
    tracker.update([TargetWaypoint("bed", 0.9, np.array([1.0, 0.0, 0.5]), 1.0, (0, 0), 0.0)])  # unconfirmed
    best = choose_target(tracker.tracks(), Pose2D(0.0, 0.0, 0.0))
    assert best is not None and best.label == "tv" and best.goal_world[0] == 2.0


def test_a_goal_given_up_at_decision_time_falls_back_to_the_next_frontier() -> None:
    agent, _, _, nav = make_agent([frontier(-3.0, 1.0, 0.7), frontier(4.0, 0.0, 0.3)])
    agent.config = AgentConfig(look_around_rad=0.0, max_decisions_per_goal=2)
    nav.speed_mps = 0.0  # never arrives
    statuses = [agent.step() for _ in range(4)]
    assert not any(s.done for s in statuses)
    assert nav.goals[:2] == [(-3.0, 1.0), (4.0, 0.0)]


def test_when_every_frontier_is_banned_the_bans_are_lifted_instead_of_stopping() -> None:
    agent, _, _, nav = make_agent([frontier(-3.0, 1.0, 0.7), frontier(4.0, 0.0, 0.3)])
    agent.selector.blacklist_point((-3.0, 1.0))
    agent.selector.blacklist_point((4.0, 0.0))
    status = agent.step()
    assert not status.done and nav.goals == [(-3.0, 1.0)]  # best first again


def test_frontiers_that_failed_max_strikes_times_end_the_search() -> None:
    agent, _, _, _ = make_agent([frontier(-3.0, 1.0, 0.7)])
    for _ in range(agent.selector.config.max_strikes):
        agent.selector.blacklist_point((-3.0, 1.0))
    status = agent.step()
    assert status.done and status.stop_reason is StopReason.NO_FRONTIER


def test_one_bumper_contact_backs_off_and_keeps_the_goal() -> None:
    agent, robot, _, nav = make_agent([frontier(-3.0, 1.0, 0.7), frontier(4.0, 0.0, 0.3)])
    agent.step()
    robot.sticky_bump_ticks = 1  # bump_next would be read by the decision's own odometry, not the drive loop
    agent.step()
    assert len(agent.bumper_layer.marks) == 1
    assert agent.goal is not None and agent.goal.xy_m == (-3.0, 1.0)
    assert agent.selector.blacklist == ()
    assert nav.goals[-1] == (-3.0, 1.0)  # re-sent after the back-off: the navigator replans


def test_a_contact_lasting_through_the_back_off_counts_once() -> None:
    agent, robot, _, _ = make_agent([frontier(-3.0, 1.0, 0.7), frontier(4.0, 0.0, 0.3)])
    agent.step()
    robot.sticky_bump_ticks = 3 * agent.config.drive.backup_ticks  # pressed all along, as when scraping furniture
    for _ in range(4):
        agent.step()
    assert agent.goal is not None and agent.goal.xy_m == (-3.0, 1.0)
    assert len(agent.bumper_layer.marks) == 1 and agent.selector.blacklist == ()
