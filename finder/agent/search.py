"""Finder's exploration planner (paper IV-D) over the Robot Protocol and injected parts.

One :meth:`FinderAgent.step` is one decision step (``decision_hz``, 2-3 Hz): capture a frame,
detect, score the scene, update the maps, track target waypoints, mark targets found, choose a
goal (a tracked target's waypoint if any, else, where ``AgentConfig.sightings.follow`` asks for it, the
frontier on the way to a target seen beyond the depth range (:mod:`finder.agent.sightings`), else the
best frontier), then run the local controller
at the robot's control rate until the next decision. The episode starts with a 360 deg turn in
place. A target is found when the robot is within ``found_distance_m`` of a target it has seen
(its tracked waypoint, or a current detection: its waypoint, or, for one standing nearer than the
depth camera measures, the bound :func:`finder.perception.waypoints.nearer_than_depth` gives); it
then leaves the maps and the search list.
Detections closer than ``min_waypoint_range_m`` do not update waypoints (VLFM); what the frames
tell of the targets, and the found rule, are :mod:`finder.agent.evidence`'s. The agent sees only
frames, odometry and detections, never simulator truth.

Baseline hooks (see :mod:`finder.method_config`): ``AgentConfig.sequential`` searches one target at a
time in list order (perception, maps and the found rule see only the current one; the next one
becomes the prompt after a find, and ``on_target_switch`` is called with it); an injected
:class:`MotionPolicy` replaces goal planning after the look-around (the random walk).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from finder.agent.drive import DriveLoop
from finder.agent.evidence import TargetEvidence, distance_m
from finder.agent.frontier_selection import FrontierSelector
from finder.agent.navigation import BumperLayer, GoalNavigator, NavPhase, NavStep
from finder.agent.sightings import SightingMemory
from finder.agent.state import AgentConfig, AgentPhase, AgentStatus, FoundTarget, Goal, MotionPolicy, TargetSwitchHook
from finder.mapping.frontiers import Frontier
from finder.mapping.grid import OccupancyGrid
from finder.mapping.maps import FinderMaps
from finder.perception.detector import Detector
from finder.perception.scene_scorer import SceneScorer
from finder.perception.tracking import TargetTracker, TrackedTarget
from finder.robot import Robot
from finder.types import STOP, Detection, OdometryReading, Pose2D, StopReason, VelocityCommand


def choose_target(tracks: Sequence[TrackedTarget], robot: Pose2D) -> TrackedTarget | None:
    """The confirmed track nearest the robot (ties: lower track id)."""
    confirmed = [t for t in tracks if t.confirmed]
    return min(confirmed, key=lambda t: (distance_m(t.goal_world, robot), t.track_id), default=None)


class FinderAgent:
    """The exploration planner; all parts are injected (see the module docstring)."""

    def __init__(
        self,
        robot: Robot,
        detector: Detector,
        scene_scorer: SceneScorer,
        maps: FinderMaps,
        navigator: GoalNavigator,
        selector: FrontierSelector,
        targets: Sequence[str],
        config: AgentConfig | None = None,
        tracker: TargetTracker | None = None,
        motion: MotionPolicy | None = None,
        on_target_switch: TargetSwitchHook | None = None,
    ) -> None:
        self.robot = robot
        self.detector = detector
        self.scene_scorer = scene_scorer
        self.maps = maps
        self.navigator = navigator
        self.selector = selector
        self.config = config or AgentConfig()
        self.evidence = TargetEvidence(self.config, tracker or TargetTracker())
        self.motion = motion
        self.on_target_switch = on_target_switch
        self.remaining: list[str] = list(dict.fromkeys(targets))
        self.maps.set_targets(self.active_targets)
        self.found: list[FoundTarget] = []
        self.frontiers: list[Frontier] = []
        self._ticks = self.config.ticks_per_decision(robot.control_period_s)
        self._phase = AgentPhase.LOOK_AROUND if self.config.look_around_rad > 0.0 else AgentPhase.TO_FRONTIER
        self._turned_rad = 0.0
        self._goal: Goal | None = None
        self._sent: Goal | None = None  # what the navigator was last sent: for a kept target, its latest estimate
        self._goal_decisions = 0
        self._grid: OccupancyGrid | None = None
        self._decisions = 0
        self._stop: StopReason | None = None
        self.last_detections: list[Detection] = []
        self._bumps = 0  # bumper contacts while pursuing the current goal
        self.driver = DriveLoop(robot, self.config.drive)  # its bumper layer marks contacts in the planned grid

    @property
    def phase(self) -> AgentPhase:
        return self._phase

    @property
    def goal(self) -> Goal | None:
        return self._goal

    @property
    def tracker(self) -> TargetTracker:
        return self.evidence.tracker

    @property
    def sightings(self) -> SightingMemory:
        return self.evidence.sightings

    @property
    def bumper_layer(self) -> BumperLayer:
        return self.driver.bumper_layer

    @property
    def active_targets(self) -> list[str]:
        """The targets searched for now: all remaining ones, or only the first in sequential mode."""
        return self.remaining[:1] if self.config.sequential else list(self.remaining)

    # -- one decision step --------------------------------------------------------------------
    def step(self) -> AgentStatus:
        if self._phase is AgentPhase.DONE:
            return self._status(())
        pose = self.robot.odometry().pose
        self.last_detections = self._perceive(pose)
        found_now = self._mark_found(pose)
        if not self.remaining:
            return self._finish(StopReason.ALL_FOUND, found_now)
        self._grid = self.bumper_layer.overlay(self.maps.occupancy_grid(), self.robot.now_s())
        if self._phase is AgentPhase.LOOK_AROUND:
            self._look_around()
            return self._status(found_now)
        if self.motion is not None:
            self._phase = AgentPhase.POLICY
            self._drive_motion(self.motion)
            return self._status(found_now)
        for _ in range(self.config.max_goal_retries):
            self._decide(pose)
            if self._goal is not None:
                break
            if self.frontiers and not self.selector.candidates(self.frontiers, pose) and not self.selector.release():
                break  # every remaining frontier failed max_strikes times
        if self._goal is None:
            return self._finish(StopReason.NO_FRONTIER, found_now)
        self._drive()
        return self._status(found_now)

    def _perceive(self, pose: Pose2D) -> list[Detection]:
        """Capture, detect, score and map one frame, and gather its evidence of the targets; returns the
        detections."""
        frame = self.robot.capture()
        detections = self.detector.detect(frame)
        active = self.active_targets
        scores = self.scene_scorer.score(frame, detections, active)
        self.maps.update(frame, detections, scores, footprint=pose)
        self.evidence.observe(frame, detections, active, pose, self.maps.occupancy_grid)
        return detections

    def _mark_found(self, pose: Pose2D) -> tuple[str, ...]:
        """Declare the targets found that the evidence says are (:meth:`TargetEvidence.is_found`)."""
        found: list[str] = []
        for label in self.active_targets:
            if self.evidence.is_found(label, pose):
                found.append(label)
                self._declare_found(label, pose)
        return tuple(found)

    def _declare_found(self, label: str, pose: Pose2D) -> None:
        self.remaining.remove(label)
        self.maps.drop_target(label)
        self.evidence.forget(label)
        self.found.append(FoundTarget(label, self.robot.now_s(), pose))
        if self._goal is not None and self._goal.label == label:
            self._clear_goal()
        if self.config.sequential and self.remaining:
            self.maps.set_targets(self.active_targets)  # the target prompt is reset to the next target
            if self.on_target_switch is not None:
                self.on_target_switch(self.remaining[0])

    def _look_around(self) -> None:
        """Turn in place through the drive loop (a bump while turning backs off as anywhere else)."""
        turn = NavStep(NavPhase.ACTIVE, VelocityCommand(0.0, self.config.look_around_radps))
        prev = self.robot.odometry().pose.yaw_rad
        for _ in range(self._ticks):
            self.driver.tick(lambda odom, now_s: turn)
            yaw = self.robot.odometry().pose.yaw_rad
            self._turned_rad += abs(math.remainder(yaw - prev, 2.0 * math.pi))
            prev = yaw
        if self._turned_rad >= self.config.look_around_rad:
            self.robot.command_velocity(STOP)
            self._phase = AgentPhase.TO_FRONTIER

    def _decide(self, pose: Pose2D) -> None:
        track = choose_target(self.evidence.followable_tracks(self.active_targets), pose)
        self.frontiers = self.maps.frontiers(pose)
        if track is not None:
            self.selector.reset_current()
            self._set_goal(Goal(AgentPhase.TO_TARGET, (float(track.goal_world[0]), float(track.goal_world[1])),
                                track.label))
            return
        sighting = self._sighting_goal(pose)
        if sighting is not None:
            self.selector.reset_current()
            self._set_goal(sighting)
            return
        choice = self.selector.select(self.frontiers, pose)
        if choice is None:
            self._clear_goal()
            return
        self._set_goal(Goal(AgentPhase.TO_FRONTIER, (choice.frontier.x_m, choice.frontier.y_m)))

    def _sighting_goal(self, pose: Pose2D) -> Goal | None:
        """The frontier on the way to a target seen beyond the depth range, among those the selector
        would admit (not banned, not under the robot)."""
        if not self.config.sightings.follow:
            return None
        admissible = self.selector.admissible(self.frontiers, pose)  # unscored: the choice is by bearing
        chosen = self.sightings.goal(self.active_targets, admissible, self.robot.now_s())
        if chosen is None:
            return None
        label, frontier = chosen
        return Goal(AgentPhase.TO_SIGHTING, (frontier.x_m, frontier.y_m), label)

    def _set_goal(self, goal: Goal) -> None:
        old = self._goal
        same = (
            old is not None
            and old.kind is goal.kind
            and old.label == goal.label
            and math.dist(old.xy_m, goal.xy_m) <= self.config.goal_change_m
        )
        self._phase = goal.kind
        if same:
            self._goal_decisions += 1
            self._goal = Goal(goal.kind, old.xy_m, goal.label) if old is not None else goal
            if goal.kind is AgentPhase.TO_TARGET:  # the waypoint's estimate moved a little: reach is judged to it
                self._send_goal(goal)
        else:
            self._goal = goal
            self._goal_decisions = 0
            self._bumps = 0
            self._send_goal(goal)
        if self._goal_decisions >= self.config.max_decisions_per_goal:
            self._give_up("took too long")

    def _send_goal(self, goal: Goal) -> None:
        self._sent = goal
        self.navigator.set_goal(goal.xy_m, self._within_m(goal))

    def _within_m(self, goal: Goal) -> float:
        """How near the navigator must come: a target's waypoint within reach, anything else itself."""
        c = self.config
        return c.found_distance_m - c.approach_margin_m if goal.kind is AgentPhase.TO_TARGET else 0.0

    def _drive(self) -> None:
        for _ in range(self._ticks):
            out = self.driver.tick(self._nav_command)
            if out.bumped:
                self._grid = self.bumper_layer.overlay(self.maps.occupancy_grid(), out.stamp_s)
                self._bumped()
            if out.backoff_ended and self._sent is not None:
                self._send_goal(self._sent)  # replan from where the back-off ended
            if out.nav is None:
                continue
            if out.nav.phase is NavPhase.FAILED:
                self._give_up(out.nav.reason)
            elif out.nav.phase is NavPhase.REACHED:
                self._reached()

    def _nav_command(self, odom: OdometryReading, now_s: float) -> NavStep:
        if self._goal is None:
            return NavStep(NavPhase.IDLE, STOP)
        assert self._grid is not None
        return self.navigator.step(odom, self._grid, now_s)

    def _bumped(self) -> None:
        """A contact: back off and replan; only repeated contacts on one goal give it up (the map
        now holds the obstacle, so the next plan usually avoids it)."""
        self._bumps += 1
        if self._bumps >= self.config.max_bumps_per_goal:
            self._give_up("bumper")
        elif self._goal is not None:
            self.navigator.clear_goal()

    def _drive_motion(self, motion: MotionPolicy) -> None:
        """The control ticks of one decision under a MotionPolicy; a bumper contact backs off first."""
        dt_s = self.robot.control_period_s

        def command(odom: OdometryReading, now_s: float) -> NavStep:
            return NavStep(NavPhase.ACTIVE, motion.command(odom, dt_s))

        for _ in range(self._ticks):
            if self.driver.tick(command).bumped:
                motion.interrupt()

    def _reached(self) -> None:
        goal = self._goal
        if goal is not None and goal.kind is AgentPhase.TO_FRONTIER:
            self.selector.blacklist_point(goal.xy_m)  # it is still a frontier at the next decision otherwise
        elif goal is not None:
            self._reject_target(goal)
        self._clear_goal()

    def _give_up(self, reason: str) -> None:
        goal = self._goal
        if goal is None:
            return
        if goal.kind is AgentPhase.TO_FRONTIER:
            self.selector.blacklist_point(goal.xy_m)
        else:
            self._reject_target(goal)
        self._clear_goal()

    def _reject_target(self, goal: Goal) -> None:
        """A waypoint (or a sighting's goal) reached yet not within epsilon, or unreachable, is not followed
        again."""
        if goal.kind is AgentPhase.TO_SIGHTING:
            self.sightings.reject(goal.xy_m)
            self.selector.blacklist_point(goal.xy_m)  # its frontier, as a frontier reached or failed is
        else:
            self.evidence.reject_waypoint(goal.label, goal.xy_m)

    def _clear_goal(self) -> None:
        self._goal, self._sent = None, None
        self._goal_decisions = 0
        self._bumps = 0
        self.navigator.clear_goal()

    def _finish(self, reason: StopReason, found_now: tuple[str, ...]) -> AgentStatus:
        self.robot.command_velocity(STOP)
        self._phase = AgentPhase.DONE
        self._stop = reason
        self._clear_goal()
        return self._status(found_now)

    def _status(self, found_now: tuple[str, ...]) -> AgentStatus:
        self._decisions += 1
        return AgentStatus(
            self._decisions - 1, self._phase, self._goal, found_now, tuple(self.remaining), self._stop,
            len(self.frontiers),
        )
