"""Navigator facade: closed-loop kinematic runs, replanning, typed failures, giving up."""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable

import numpy as np
import pytest

from finder.footprint import TURTLEBOT2
from finder.mapping.grid import OCCUPIED, UNKNOWN, GridSpec, OccupancyGrid
from finder.planning.astar import AStarPlanner
from finder.planning.navigator import NavFailure, Navigator, NavigatorConfig, NavState
from finder.planning.ompl_planner import OmplPlanner
from finder.planning.recovery import RecoveryConfig
from finder.planning.result import GlobalPlanner, PlanFailureReason
from finder.types import OdometryReading, Pose2D, VelocityCommand

SPEC = GridSpec.centered(10.0, 10.0, 0.05)
BODY_RADIUS_M = TURTLEBOT2.body_radius_m
DT = 0.1


def _two_rooms(door: bool = True) -> OccupancyGrid:
    """Outer walls plus a 0.15 m wall at x = 0 with a 0.9 m door centred at y = 1."""
    data = np.zeros(SPEC.shape, dtype=np.int8)
    data[:2, :] = data[-2:, :] = data[:, :2] = data[:, -2:] = OCCUPIED
    data[:, 100:103] = OCCUPIED
    if door:
        r0 = int(SPEC.world_to_cell(0.0, 0.55)[0])
        data[r0 : r0 + 18, 100:103] = 0
    return OccupancyGrid(SPEC, data)


def _integrate(pose: Pose2D, cmd: VelocityCommand) -> Pose2D:
    """Exact unicycle motion over one control period."""
    v, w = cmd.linear_mps, cmd.angular_radps
    if abs(w) < 1e-9:
        return Pose2D(
            pose.x_m + v * DT * math.cos(pose.yaw_rad), pose.y_m + v * DT * math.sin(pose.yaw_rad), pose.yaw_rad
        )
    yaw = pose.yaw_rad + w * DT
    x = pose.x_m + v / w * (math.sin(yaw) - math.sin(pose.yaw_rad))
    y = pose.y_m - v / w * (math.cos(yaw) - math.cos(pose.yaw_rad))
    return Pose2D(x, y, math.remainder(yaw, 2 * math.pi))


def _run(
    nav: Navigator, grid: OccupancyGrid | Callable[[float], OccupancyGrid], pose: Pose2D, ticks: int
) -> tuple[NavState, list[Pose2D], float]:
    """Closed loop on a fixed map, or on ``grid(t)`` for a map that changes."""
    v = w = 0.0
    poses = [pose]
    for k in range(ticks):
        t = k * DT
        status = nav.step(OdometryReading(t, pose, v, w, False), grid(t) if callable(grid) else grid, t)
        if status.state in (NavState.REACHED, NavState.FAILED):
            return status.state, poses, t
        v, w = status.command.linear_mps, status.command.angular_radps
        pose = _integrate(pose, status.command)
        poses.append(pose)
    return NavState.ACTIVE, poses, ticks * DT


def _min_wall_distance_m(grid: OccupancyGrid, poses: list[Pose2D]) -> float:
    return _min_distance_m(grid, grid.occupied(), poses)


def _min_distance_m(grid: OccupancyGrid, cells: np.ndarray, poses: list[Pose2D]) -> float:
    rows, cols = np.nonzero(cells)
    x, y = grid.spec.cell_to_world(rows, cols)
    half = grid.spec.resolution_m / 2
    best = math.inf
    for p in poses:  # distance from the robot centre to the nearest square of ``cells``
        dx = np.maximum(np.abs(x - p.x_m) - half, 0.0)
        dy = np.maximum(np.abs(y - p.y_m) - half, 0.0)
        best = min(best, float(np.hypot(dx, dy).min()))
    return best


def _reach_through_door(planner: GlobalPlanner) -> None:
    grid = _two_rooms()
    nav = Navigator(planner)
    nav.set_goal((3.0, -2.5))
    state, poses, t = _run(nav, grid, Pose2D(-3.0, -2.0, math.pi / 2), ticks=900)
    assert state is NavState.REACHED, (state, poses[-1])
    assert math.hypot(poses[-1].x_m - 3.0, poses[-1].y_m + 2.5) <= nav.config.goal_tolerance_m + 0.05
    assert _min_wall_distance_m(grid, poses) > BODY_RADIUS_M  # no wall contact
    # 0.3 m/s over a ~8.5 m route: at least ~28 s, and not absurdly slow.
    assert 25.0 < t < 80.0


@pytest.mark.slow
def test_kinematic_closed_loop_reaches_a_goal_through_a_door_with_astar() -> None:
    _reach_through_door(AStarPlanner())


@pytest.mark.slow
def test_kinematic_closed_loop_reaches_a_goal_through_a_door_with_ompl() -> None:
    _reach_through_door(OmplPlanner(rng=np.random.default_rng(4)))


def test_obstacle_appearing_on_the_path_triggers_a_replan() -> None:
    grid = _two_rooms()
    nav = Navigator(AStarPlanner())
    nav.set_goal((-3.0, 3.0))
    pose = Pose2D(-3.0, -3.0, math.pi / 2)
    first = nav.step(OdometryReading(0.0, pose, 0.0, 0.0, False), grid, 0.0)
    assert first.state is NavState.ACTIVE and first.replans == 1
    data = grid.data.copy()
    r, c = SPEC.world_to_cell(-3.0, 0.0)
    data[int(r) - 2 : int(r) + 2, int(c) - 10 : int(c) + 10] = OCCUPIED  # a 1 m box across the path
    blocked = OccupancyGrid(SPEC, data)
    second = nav.step(OdometryReading(0.1, pose, 0.0, 0.0, False), blocked, 0.1)
    assert second.replans == 2 and second.path_xy_m is not None
    assert max(abs(x + 3.0) for x, _ in second.path_xy_m) > 0.5  # goes around the box
    third = nav.step(OdometryReading(0.2, pose, 0.0, 0.0, False), blocked, 0.2)
    assert third.replans == 2  # unchanged map: no further replan


def _object_seen_from_the_west() -> OccupancyGrid:
    """A 0.2 x 1.0 m object at x = 1.9..2.1 in a seen room; everything east of it never seen."""
    data = np.zeros(SPEC.shape, dtype=np.int8)
    data[:2, :] = data[-2:, :] = data[:, :2] = data[:, -2:] = OCCUPIED
    r0, c0 = (int(v) for v in SPEC.world_to_cell(1.9, -0.5))
    data[r0 : r0 + 20, c0 : c0 + 4] = OCCUPIED
    data[2:-2, c0 + 4 : -2] = UNKNOWN
    return OccupancyGrid(SPEC, data)


def test_a_goal_to_come_near_ends_on_the_seen_side_within_reach() -> None:
    grid = _object_seen_from_the_west()
    goal, start = (2.2, 0.0), Pose2D(-3.0, 0.0, 0.0)  # a waypoint 0.1 m behind the object's seen face
    plain = Navigator(AStarPlanner())
    plain.set_goal(goal)
    first = plain.step(OdometryReading(0.0, start, 0.0, 0.0, False), grid, 0.0)
    assert first.path_xy_m is not None and first.path_xy_m[-1][0] > 2.1  # round it, into unseen space
    nav = Navigator(AStarPlanner())
    nav.set_goal(goal, within_m=0.9)
    state, poses, _ = _run(nav, grid, start, ticks=600)
    assert state is NavState.REACHED, poses[-1]
    end = poses[-1]
    # Reached on entering the reach (a tick moves 3 cm), short of the path's end 0.53 m from the goal.
    assert end.x_m < 1.9 and 0.85 < math.dist((end.x_m, end.y_m), goal) <= 0.9
    assert all(p.x_m < 1.9 for p in poses)  # never round the object
    # A waypoint on the seen face: the path ends 0.35 m inside the reach, at x = 1.375 (its stand-in, the
    # nearest free cell, would be 0.23 m from it).
    deep = Navigator(AStarPlanner())
    deep.set_goal((1.9, 0.0), within_m=0.9)
    status = deep.step(OdometryReading(0.0, start, 0.0, 0.0, False), grid, 0.0)
    assert status.path_xy_m is not None and 0.5 < math.dist(status.path_xy_m[-1], (1.9, 0.0)) <= 0.55
    with pytest.raises(ValueError, match="within_m"):
        nav.set_goal(goal, within_m=-1.0)


def test_a_goal_to_come_near_that_moves_a_little_keeps_its_path_and_is_reached_where_it_is_now() -> None:
    grid, start = _object_seen_from_the_west(), Pose2D(-3.0, 0.0, 0.0)
    nav = Navigator(AStarPlanner())
    nav.set_goal((1.9, 0.0), within_m=0.9)
    first = nav.step(OdometryReading(0.0, start, 0.0, 0.0, False), grid, 0.0)
    nav.set_goal((2.1, 0.0), within_m=0.9)  # the waypoint's estimate moved 0.2 m away
    second = nav.step(OdometryReading(0.1, start, 0.0, 0.0, False), grid, 0.1)
    assert first.replans == second.replans == 1
    state, poses, _ = _run(nav, grid, start, ticks=600)
    assert state is NavState.REACHED
    assert 0.85 < math.dist((poses[-1].x_m, poses[-1].y_m), (2.1, 0.0)) <= 0.9  # reach judged to the new point
    # Moves add up against the goal as set, not as last moved: 0.2 m then 0.2 m more replans.
    again = Navigator(AStarPlanner())
    for k, x in enumerate((1.9, 2.1, 2.3)):
        again.set_goal((x, 0.0), within_m=0.9)
        status = again.step(OdometryReading(0.1 * k, start, 0.0, 0.0, False), grid, 0.1 * k)
    assert status.replans == 2


def test_a_goal_to_come_near_that_moves_past_its_shallow_approach_point_replans() -> None:
    grid, start = _object_seen_from_the_west(), Pose2D(-3.0, 0.0, 0.0)
    nav = Navigator(AStarPlanner())
    # 0.2 m behind the face: free cells end at x = 1.675 (0.22 m inflation), outside the deep radius
    # (0.55 m); within the shallow one (0.82 m) the nearest to the start is at x = 1.525.
    nav.set_goal((2.3, 0.0), within_m=0.9)
    first = nav.step(OdometryReading(0.0, start, 0.0, 0.0, False), grid, 0.0)
    assert first.path_xy_m is not None and math.dist(first.path_xy_m[-1], (2.3, 0.0)) == pytest.approx(0.775, abs=0.01)
    nav.set_goal((2.45, 0.0), within_m=0.9)  # 0.15 m on: the path's end, 0.925 m away, is beyond the reach
    second = nav.step(OdometryReading(0.1, start, 0.0, 0.0, False), grid, 0.1)
    assert second.replans == 2 and second.path_xy_m is not None
    assert math.dist(second.path_xy_m[-1], (2.45, 0.0)) <= 0.9 - 0.08


def test_an_approach_point_blocked_in_the_planning_view_is_replaced_by_a_stand_in_still_within_reach() -> None:
    # An object at x = 1.4..1.6 and a patch never seen at x = 0.5..0.8, |y| < 0.2, 0.5 m ahead of the robot.
    # The approach point, (0.925, -0.025), lies 0.575 m from the goal and 0.125 m from the patch: the
    # planner's view blocks it (unseen space near the robot, with the robot's radius). The plan ends at
    # the view's stand-in 0.1 m further on, still inside the reach, and the goal is reached round the patch.
    data = np.zeros(SPEC.shape, dtype=np.int8)
    data[:2, :] = data[-2:, :] = data[:, :2] = data[:, -2:] = OCCUPIED
    r0, c0 = (int(v) for v in SPEC.world_to_cell(1.425, -0.275))  # cell centres: no rounding at the edges
    data[r0 : r0 + 12, c0 : c0 + 4] = OCCUPIED
    r0, c0 = (int(v) for v in SPEC.world_to_cell(0.525, -0.175))
    data[r0 : r0 + 8, c0 : c0 + 6] = UNKNOWN
    grid, goal, start = OccupancyGrid(SPEC, data), (1.5, 0.0), Pose2D(0.0, 0.0, 0.0)
    nav = Navigator(AStarPlanner())
    nav.set_goal(goal, within_m=0.95)
    first = nav.step(OdometryReading(0.0, start, 0.0, 0.0, False), grid, 0.0)
    assert first.path_xy_m is not None
    assert first.path_xy_m[-1] == pytest.approx((1.025, -0.025), abs=1e-6)
    state, poses, _ = _run(nav, grid, start, ticks=600)
    end = (poses[-1].x_m, poses[-1].y_m)
    assert state is NavState.REACHED and 0.8 < math.dist(end, goal) <= 0.95
    assert _min_distance_m(grid, grid.unknown(), poses) > BODY_RADIUS_M  # round the patch, not over it


def test_unreachable_goal_fails_with_the_planner_reason_after_bounded_retries() -> None:
    cleared: list[Pose2D] = []
    nav = Navigator(
        AStarPlanner(), NavigatorConfig(max_plan_failures=2), on_clear_obstacles=lambda p, r: cleared.append(p)
    )
    nav.set_goal((3.0, 0.0))
    state, _, t = _run(nav, _two_rooms(door=False), Pose2D(-3.0, 0.0, 0.0), ticks=100)
    assert state is NavState.FAILED
    status = nav.step(OdometryReading(t, Pose2D(-3.0, 0.0, 0.0), 0.0, 0.0, False), _two_rooms(False), t)
    assert status.failure is NavFailure.PLAN_FAILED
    assert status.plan_failure is PlanFailureReason.GOAL_UNREACHABLE
    assert len(cleared) == 2 and 1.9 < t < 2.5  # three attempts one retry period apart


def test_a_robot_that_never_moves_gives_up() -> None:
    cleared: list[float] = []
    config = NavigatorConfig(recovery=RecoveryConfig(stuck_timeout_s=2.0, max_recoveries=2, behaviour_timeout_s=1.0))
    nav = Navigator(AStarPlanner(), config, on_clear_obstacles=lambda p, r: cleared.append(r))
    nav.set_goal((-3.0, 3.0))
    pose = Pose2D(-3.0, -3.0, math.pi / 2)
    grid = _two_rooms()
    status = None
    for k in range(200):  # odometry frozen: wheels spin, robot does not move
        status = nav.step(OdometryReading(k * DT, pose, 0.0, 0.0, False), grid, k * DT)
        if status.state is NavState.FAILED:
            break
    assert status is not None and status.state is NavState.FAILED and status.failure is NavFailure.GAVE_UP
    assert cleared == [config.recovery.clear_radius_m]


def test_goal_moving_a_little_keeps_the_path_and_far_replans() -> None:
    nav = Navigator(AStarPlanner())
    grid = _two_rooms()
    odom = OdometryReading(0.0, Pose2D(-3.0, -3.0, 0.0), 0.0, 0.0, False)
    nav.set_goal((-3.0, 3.0))
    assert nav.step(odom, grid, 0.0).replans == 1
    nav.set_goal((-3.1, 3.0))
    assert nav.step(odom, grid, 0.1).replans == 1
    nav.set_goal((-2.0, 3.0))
    assert nav.step(odom, grid, 0.2).replans == 2


def test_a_goal_projected_onto_the_robot_position_fails_instead_of_being_reached() -> None:
    # The goal lies inside the wall; its nearest reachable free cell is where the robot stands.
    nav = Navigator(AStarPlanner())
    nav.set_goal((0.07, 3.0))
    state, _, t = _run(nav, _two_rooms(), Pose2D(-0.42, 3.0, 0.0), ticks=5)
    assert state is NavState.FAILED
    status = nav.step(OdometryReading(t, Pose2D(-0.42, 3.0, 0.0), 0.0, 0.0, False), _two_rooms(), t)
    assert status.failure is NavFailure.GOAL_AT_START


def test_a_projected_goal_away_from_the_robot_is_still_driven_to() -> None:
    nav = Navigator(AStarPlanner())
    nav.set_goal((0.07, 3.0))
    state, poses, _ = _run(nav, _two_rooms(), Pose2D(-2.0, 3.0, 0.0), ticks=200)
    assert state is NavState.REACHED and poses[-1].x_m > -0.6


def test_a_goal_projected_off_a_guess_the_map_later_drops_is_reached_itself() -> None:
    # A blob around the goal (a blind-zone guess, say) puts the first stand-in ~0.55 m short of it.
    # The map drops the blob while the robot drives; on reaching the stand-in the goal is projected
    # again, and this time it is free. With the blob kept, the stand-in is the end.
    goal = (-2.5, 3.0)
    blob = _two_rooms()
    r, c = (int(v) for v in SPEC.world_to_cell(*goal))
    blob.data[r - 6 : r + 7, c - 6 : c + 7] = OCCUPIED
    clear = _two_rooms()
    for grid, expect_m in ((lambda t: blob if t < 2.0 else clear, 0.25), (lambda t: blob, None)):
        nav = Navigator(AStarPlanner())
        nav.set_goal(goal)
        state, poses, _ = _run(nav, grid, Pose2D(-4.2, 3.0, 0.0), ticks=300)
        miss = math.hypot(poses[-1].x_m - goal[0], poses[-1].y_m - goal[1])
        assert state is NavState.REACHED
        assert miss <= expect_m if expect_m is not None else miss > 0.4


def test_at_a_projected_stand_in_the_robot_turns_to_face_the_goal_before_settling() -> None:
    # The goal lies near the top edge of a blob; its stand-in is ~0.45 m north of it, reached
    # heading east. The camera looks at the goal (south) before the navigator reports REACHED.
    goal = (-2.5, 3.1)
    grid = _two_rooms()
    r0, c0 = (int(v) for v in SPEC.world_to_cell(-3.5, 2.6))
    r1, c1 = (int(v) for v in SPEC.world_to_cell(-2.2, 3.3))
    grid.data[r0:r1, c0:c1] = OCCUPIED
    nav = Navigator(AStarPlanner())
    nav.set_goal(goal)
    state, poses, _ = _run(nav, grid, Pose2D(-4.2, 3.8, 0.0), ticks=400)
    end = poses[-1]
    assert state is NavState.REACHED and end.y_m > 3.4
    bearing = math.atan2(goal[1] - end.y_m, goal[0] - end.x_m)
    assert abs(math.remainder(bearing - end.yaw_rad, 2 * math.pi)) < 0.2


def _path_through(grid: OccupancyGrid) -> np.ndarray:
    nav = Navigator(AStarPlanner())
    nav.set_goal((3.0, 0.0))
    status = nav.step(OdometryReading(0.0, Pose2D(0.0, 0.0, 0.0), 0.0, 0.0, False), grid, 0.0)
    assert status.state is NavState.ACTIVE and status.path_xy_m is not None
    return status.path_xy_m


def _unseen_patch(data: np.ndarray) -> np.ndarray:
    """A 0.3 x 0.3 m patch never seen, 0.5 m ahead of the robot at the origin; its cells' centres."""
    r0, c0 = (int(v) for v in SPEC.world_to_cell(0.5, -0.15))
    data[r0 : r0 + 6, c0 : c0 + 6] = -1
    rows, cols = np.nonzero(data == -1)
    return np.stack(SPEC.cell_to_world(rows, cols), axis=-1)


def test_the_plan_goes_round_unseen_space_near_the_robot_and_through_it_only_when_it_must() -> None:
    data = np.zeros(SPEC.shape, dtype=np.int8)
    patch = _unseen_patch(data)
    path = _path_through(OccupancyGrid(SPEC, data))
    dense = np.concatenate([np.linspace(a, b, 40) for a, b in itertools.pairwise(path)])
    gap = np.hypot(dense[:, None, 0] - patch[None, :, 0], dense[:, None, 1] - patch[None, :, 1]).min()
    assert gap > 0.21  # round it, with the controller's radius: it would not drive through
    walls = data.copy()
    r_lo, _ = (int(v) for v in SPEC.world_to_cell(0.0, -0.45))
    r_hi, _ = (int(v) for v in SPEC.world_to_cell(0.0, 0.45))
    walls[: r_lo + 1, :] = OCCUPIED  # a corridor 0.9 m wide: the patch fills its middle
    walls[r_hi:, :] = OCCUPIED
    path = _path_through(OccupancyGrid(SPEC, walls))  # only through unknown: still a path (the robot looks first)
    assert path[-1][0] == pytest.approx(3.0, abs=0.05)
