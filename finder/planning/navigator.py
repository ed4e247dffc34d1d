"""Point-goal navigation: global planner + dynamic-window controller + recoveries.

``step`` is called once per control tick. It replans when there is no path, when the goal
moved, when the map changed under the remaining path, or when a recovery asks for it. A
planning failure is retried ``max_plan_failures`` times (with a request to clear stale
obstacles) before the goal fails with the planner's reason.

A goal may be one to come near rather than reach (``set_goal(..., within_m)``, a target object):
the path then ends at a seen free cell within reach of it.

Unseen space near the robot is planned round when seen space allows (the controller will not
drive into it); when it does not, the path goes through it and a stall starts a recovery that
faces it and backs away, so that the Kinect, blind below 0.8 m, can see it.
"""

from __future__ import annotations

import enum
import math
import zlib
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from finder.geometry import wrap_angle
from finder.mapping.grid import OccupancyGrid
from finder.planning.costmap import Costmap, CostmapConfig, build_costmap
from finder.planning.dwa import DwaConfig, DynamicWindowController, path_progress, point_at
from finder.planning.endpoints import approach_point
from finder.planning.lines import first_blocked_segment
from finder.planning.recovery import RecoveryConfig, RecoveryMachine, RecoveryMode, RecoveryOutput, turn_to_face
from finder.planning.result import XY, FloatArray, GlobalPlanner, PlanFailure, PlanFailureReason, PlanSuccess, as_xy
from finder.types import STOP, OdometryReading, Pose2D, VelocityCommand

UNSEEN_WINDOW_SLACK_M = 0.5  # the robot may move this far before the unseen window is recentred
UNSEEN_AHEAD_M = 1.5  # how far along the path a recovery looks for the unseen space to face
# Approach points (set_goal's within_m) lie APPROACH_DEPTH_M inside the reach where the map allows: the
# robot then still moves at speed when it comes within reach, so the decision that sees it there is not
# one that caught it crawling at the edge (which made claims at 0.96 m). Else as deep as the controller,
# slowing to a stop just short of a path's end, still gets it inside.
APPROACH_DEPTH_M = 0.35
APPROACH_SLACK_M = 0.005


class NavState(enum.Enum):
    IDLE = "idle"
    ACTIVE = "active"
    REACHED = "reached"
    FAILED = "failed"


class NavFailure(enum.Enum):
    PLAN_FAILED = "plan_failed"
    GAVE_UP = "gave_up"  # recoveries exhausted without progress
    GOAL_AT_START = "goal_projected_to_start"  # the goal is blocked/unknown and its nearest free cell is where we stand


@dataclass(frozen=True)
class NavigatorConfig:
    costmap: CostmapConfig = field(default_factory=CostmapConfig)
    dwa: DwaConfig = field(default_factory=DwaConfig)
    recovery: RecoveryConfig = field(default_factory=RecoveryConfig)
    goal_tolerance_m: float = 0.25
    goal_moved_m: float = 0.3  # a set_goal closer than this to the current goal keeps the path
    start_escape_m: float = 0.3  # how far a start inside the inflation looks for a free cell (as the planners')
    max_plan_failures: int = 3
    plan_retry_s: float = 1.0
    # Unseen cells this close to the robot, grown by the controller's radius plus a cell, are
    # obstacles to the global planner while a path through seen space exists: the controller will
    # not drive into them. 0 keeps all unknown free.
    unseen_blocked_within_m: float = 1.0


@dataclass(frozen=True)
class NavStatus:
    command: VelocityCommand
    state: NavState
    failure: NavFailure | None = None
    plan_failure: PlanFailureReason | None = None
    recovery: RecoveryMode = RecoveryMode.NONE
    replans: int = 0
    path_xy_m: FloatArray | None = None


ClearCallback = Callable[[Pose2D, float], None]


class Navigator:
    def __init__(
        self,
        planner: GlobalPlanner,
        config: NavigatorConfig | None = None,
        on_clear_obstacles: ClearCallback | None = None,
    ) -> None:
        self.config = config or NavigatorConfig()
        self.planner = planner
        self.controller = DynamicWindowController(self.config.dwa)
        self.recovery = RecoveryMachine(self.config.recovery)
        self.on_clear_obstacles = on_clear_obstacles  # the CLEAR recovery erases obstacles near the robot in the map
        self._goal: XY | None = None
        self._goal_set: XY | None = None  # the goal as last set anew (a goal to come near may have moved since)
        self._within_m = 0.0  # > 0: the goal is to be come near, to within this (see set_goal)
        self._grid: OccupancyGrid | None = None  # the map of the last step (its seen cells, for approach points)
        self._target: XY | None = None  # the goal the path ends at (projected if needed)
        self._target_projected = False
        self._ends_at_approach = False  # the path ends at an approach point: reached once within _within_m of the goal
        self._faced_goal = False  # at a projected stand-in: turned to look at the goal itself
        self._plan_key: tuple[int, int] | None = None  # the map the path was planned on
        self._path: FloatArray | None = None
        self._need_plan = False
        self._plan_failures = 0
        self._next_plan_s = -math.inf
        self._replans = 0
        self._final: NavStatus | None = None
        self._map_key: tuple[int, int] | None = None
        self._costmap: Costmap | None = None
        self._unseen_centre: tuple[float, float] | None = None  # where the costmap's unseen window is

    def set_goal(self, goal: XY, now_s: float = 0.0, within_m: float = 0.0) -> None:
        """``within_m`` > 0: the goal is reached once the robot is that close to it (Euclidean). The path
        then ends at the seen free cell nearest to the robot among those well inside that reach (see
        APPROACH_DEPTH_M; chosen anew at each plan), instead of at the goal or the free cell nearest to
        it, which may lie behind it or in space never seen; with no such cell, as for ``within_m`` = 0.
        Such a goal moved less than ``goal_moved_m`` (a waypoint's estimate) keeps the path, but reach is
        judged to where it is now."""
        g = as_xy(goal, "goal")
        if not within_m >= 0.0:
            raise ValueError(f"within_m must be >= 0, got {within_m}")
        anchor = self._goal_set
        if (anchor is not None and self._final is None and within_m == self._within_m
                and math.dist(g, anchor) < self.config.goal_moved_m):
            if within_m > 0.0:
                self._goal = g
                end = self._target
                if self._ends_at_approach and end is not None and math.dist(end, g) > within_m - self._depths_m()[1]:
                    self._need_plan = True  # the path's end is no longer inside the reach of where it is now
            return
        self._goal, self._goal_set, self._final, self._within_m = g, g, None, within_m
        self._need_plan, self._plan_failures, self._next_plan_s = True, 0, -math.inf
        self.recovery.reset(now_s)

    def cancel(self) -> None:
        self._goal, self._goal_set, self._path, self._final = None, None, None, None

    def step(self, odom: OdometryReading, grid: OccupancyGrid, now_s: float) -> NavStatus:
        if self._final is not None:
            return self._final
        if self._goal is None:
            return NavStatus(STOP, NavState.IDLE)
        pose = odom.pose
        costmap, map_changed = self._costmap_for(grid, pose)
        if self._reached(pose) and not self._reproject(costmap, pose):
            turn = self._face_goal(costmap, pose)
            if turn is not None:
                return NavStatus(turn, NavState.ACTIVE, replans=self._replans, path_xy_m=self._path)
            return self._finish(NavStatus(STOP, NavState.REACHED, replans=self._replans, path_xy_m=self._path))
        if map_changed and self._path is not None and self._path_blocked(costmap, pose):
            self._need_plan = True
        if self._need_plan or self._path is None:
            failed = self._replan(costmap, pose, now_s)
            if failed is not None:
                return failed
        assert self._path is not None
        out = self.controller.compute(pose, odom.linear_mps, odom.angular_radps, self._path, costmap)
        held = out.held_by_unseen_xy_m
        held_bearing = None if held is None else math.atan2(held[1] - pose.y_m, held[0] - pose.x_m)
        rec = self.recovery.update(
            odom, out.remaining_m, now_s, lambda: self._unseen_ahead_yaw(costmap, pose), held_bearing
        )
        if rec.mode is RecoveryMode.BACK_UP and rec.command is not None and rec.command.linear_mps < 0.0 \
                and not self._can_reverse(costmap, odom, rec):
            rec = self.recovery.abort(now_s)
        if rec.gave_up:
            return self._finish(NavStatus(STOP, NavState.FAILED, NavFailure.GAVE_UP, replans=self._replans))
        if rec.request_clear:
            self._clear(pose)
        if rec.request_replan:
            self._need_plan = True
        command = rec.command if rec.command is not None else out.command
        return NavStatus(command, NavState.ACTIVE, recovery=rec.mode, replans=self._replans, path_xy_m=self._path)

    def _replan(self, costmap: Costmap, pose: Pose2D, now_s: float) -> NavStatus | None:
        """Plan now if allowed; a status to return this tick when there is no usable path."""
        assert self._goal is not None
        if now_s < self._next_plan_s:
            return NavStatus(STOP, NavState.ACTIVE, replans=self._replans)
        result, approach = self._plan(costmap, pose)
        if isinstance(result, PlanFailure):
            self._plan_failures += 1
            self._next_plan_s = now_s + self.config.plan_retry_s
            if self._plan_failures > self.config.max_plan_failures:
                status = NavStatus(STOP, NavState.FAILED, NavFailure.PLAN_FAILED, result.reason, replans=self._replans)
                return self._finish(status)
            self._clear(pose)
            self._path = None
            return NavStatus(STOP, NavState.ACTIVE, plan_failure=result.reason, replans=self._replans)
        if not approach and self._projected_onto(result.goal_projected, result.goal_xy_m, pose):
            # Driving "to" it would report REACHED at once although the goal itself was never approached.
            return self._finish(NavStatus(STOP, NavState.FAILED, NavFailure.GOAL_AT_START, replans=self._replans))
        self._adopt(result, approach)
        return None

    def _plan(self, costmap: Costmap, pose: Pose2D) -> tuple[PlanSuccess | PlanFailure, bool]:
        """The plan, and whether it ends at an approach point (see ``set_goal``)."""
        assert self._goal is not None
        approach = None
        if self._within_m > 0.0 and self._grid is not None:
            radii = [r for r in (self._within_m - d for d in self._depths_m()) if r > 0.0]
            seen, start = ~self._grid.unknown(), (pose.x_m, pose.y_m)
            approach = approach_point(costmap, seen, start, self._goal, radii, self.config.start_escape_m)
        end = self._goal if approach is None else approach
        view = self._planning_view(costmap, pose)
        result = self.planner.plan(view, pose, end)
        if isinstance(result, PlanFailure) and view is not costmap:
            # Nothing through seen space: take the path through unknown; the controller turns to look first.
            result = self.planner.plan(costmap, pose, end)
        return result, approach is not None

    def _depths_m(self) -> tuple[float, float]:
        """How far inside the reach an approach point lies: deep where the map allows, else as shallow as
        the controller, slowing to a stop just short of a path's end, still ends inside it."""
        return APPROACH_DEPTH_M, 0.5 * self.config.dwa.goal_tolerance_m + APPROACH_SLACK_M

    def _adopt(self, result: PlanSuccess, approach: bool = False) -> None:
        self._replans += 1
        self._path, self._target, self._ends_at_approach = result.path_xy_m, result.goal_xy_m, approach
        self._target_projected, self._plan_key = result.goal_projected, self._map_key
        self._faced_goal = False
        self._need_plan, self._plan_failures = False, 0
        self.recovery.rebase()

    def _face_goal(self, costmap: Costmap, pose: Pose2D) -> VelocityCommand | None:
        """At a projected stand-in, turn in place to face the goal before settling for the stand-in,
        so that the camera sees what blocks it (the next tick then projects the goal again); None
        when done, not projected, or too close to an obstacle to turn safely."""
        assert self._goal is not None
        if not self._target_projected or self._faced_goal:
            return None
        error = wrap_angle(math.atan2(self._goal[1] - pose.y_m, self._goal[0] - pose.x_m) - pose.yaw_rad)
        clear = costmap.clearance_at(pose.x_m, pose.y_m) >= self.config.dwa.robot_radius_m
        turn = turn_to_face(error, self.config.recovery.rotate_speed_radps) if clear else None
        if turn is not None:
            return turn
        self._faced_goal, self._plan_key = True, None  # look again at the map now in view
        return STOP if clear else None

    def _reproject(self, costmap: Costmap, pose: Pose2D) -> bool:
        """On reaching a stand-in for a goal that was projected off an obstacle on an older map,
        project the goal again on this one: what blocked it may have been a guess the map has
        since corrected. True when the new stand-in lies beyond the goal tolerance (drive on)."""
        if not self._target_projected or self._plan_key == self._map_key:
            return False
        result, approach = self._plan(costmap, pose)
        self._plan_key = self._map_key
        if isinstance(result, PlanFailure):
            return False
        target = result.goal_xy_m
        if math.hypot(target[0] - pose.x_m, target[1] - pose.y_m) <= self.config.goal_tolerance_m:
            return False
        self._adopt(result, approach)
        return True

    def _unseen_ahead_yaw(self, costmap: Costmap, pose: Pose2D) -> float | None:
        """Bearing of the first path point within the robot radius of unseen space (None if none)."""
        if self._path is None or not self.config.dwa.avoid_unseen:
            return None
        s_now, _, _, arc = path_progress(self._path, pose.x_m, pose.y_m)
        ahead = point_at(self._path, arc, s_now + np.arange(0.0, UNSEEN_AHEAD_M, costmap.spec.resolution_m))
        unseen = costmap.unknown_clearance_at_xy(ahead[:, 0], ahead[:, 1]) < self.config.dwa.robot_radius_m
        if not unseen.any():
            return None
        x, y = ahead[int(np.argmax(unseen))]
        return math.atan2(y - pose.y_m, x - pose.x_m)

    def _can_reverse(self, costmap: Costmap, odom: OdometryReading, rec: RecoveryOutput) -> bool:
        """Whether backing up keeps clear of mapped obstacles and unseen space over the controller's
        horizon (the Kinect looks forward: what is behind is known only from the map). With the
        bumper pressed, only mapped obstacles count: staying pinned is worse than the unknown."""
        assert rec.command is not None
        x, y, _ = self.controller.rollout(odom.pose, np.array([rec.command.linear_mps]), np.array([0.0]))
        return bool(self.controller.admissible(costmap, odom.pose, x, y, unseen=not odom.bumper_pressed)[0])

    def _planning_view(self, costmap: Costmap, pose: Pose2D) -> Costmap:
        c = self.config
        if c.unseen_blocked_within_m <= 0.0 or not c.dwa.avoid_unseen:
            return costmap
        margin = c.dwa.robot_radius_m + costmap.spec.resolution_m
        return costmap.blocking_unseen_near(
            pose.x_m, pose.y_m, c.unseen_blocked_within_m, margin, spare_m=c.dwa.robot_radius_m
        )

    def _projected_onto(self, projected: bool, target: XY, pose: Pose2D) -> bool:
        """A projected goal whose reachable stand-in lies within the goal tolerance of the robot."""
        assert self._goal is not None
        near = math.hypot(target[0] - pose.x_m, target[1] - pose.y_m) <= self.config.goal_tolerance_m
        goal_near = math.hypot(self._goal[0] - pose.x_m, self._goal[1] - pose.y_m) <= self.config.goal_tolerance_m
        return projected and near and not goal_near

    def _reached(self, pose: Pose2D) -> bool:
        if self._target is None or self._path is None or self._need_plan:
            return False
        if self._ends_at_approach:
            assert self._goal is not None
            return math.hypot(self._goal[0] - pose.x_m, self._goal[1] - pose.y_m) <= self._within_m
        return math.hypot(self._target[0] - pose.x_m, self._target[1] - pose.y_m) <= self.config.goal_tolerance_m

    def _costmap_for(self, grid: OccupancyGrid, pose: Pose2D) -> tuple[Costmap, bool]:
        """The costmap of ``grid`` (rebuilt when it changes), with unseen space measured in a window
        round the robot (rebuilt too when the robot nears the window's edge); whether the map changed."""
        self._grid = grid
        key = (id(grid.data), zlib.crc32(np.ascontiguousarray(grid.data).tobytes()))
        centre = self._unseen_centre
        moved = centre is None or math.hypot(pose.x_m - centre[0], pose.y_m - centre[1]) > UNSEEN_WINDOW_SLACK_M
        if self._costmap is not None and key == self._map_key and not moved:
            return self._costmap, False
        # Every use of unseen space is near the robot (the path ahead, the controller's rollouts, the
        # planner's view within unseen_blocked_within_m); distances that matter are < 0.3 m, so 0.5 m
        # of margin inside the window keeps them exact.
        half = max(self.config.unseen_blocked_within_m, UNSEEN_AHEAD_M) + UNSEEN_WINDOW_SLACK_M + 0.5
        self._unseen_centre = (pose.x_m, pose.y_m)
        costmap = build_costmap(grid, self.config.costmap, (pose.x_m, pose.y_m, half))
        changed = key != self._map_key
        self._map_key, self._costmap = key, costmap
        return costmap, changed

    def _path_blocked(self, costmap: Costmap, pose: Pose2D) -> bool:
        assert self._path is not None
        s_now, _, _, arc = path_progress(self._path, pose.x_m, pose.y_m)
        first = max(int(np.searchsorted(arc, s_now, side="right")) - 1, 0)
        return first_blocked_segment(costmap, self._path, first) is not None

    def _clear(self, pose: Pose2D) -> None:
        if self.on_clear_obstacles is not None:
            self.on_clear_obstacles(pose, self.config.recovery.clear_radius_m)

    def _finish(self, status: NavStatus) -> NavStatus:
        self._final = status
        return status
