"""Point-goal navigation trials in the twin: room to room through doors, on the map built online.

A trial takes a generated house (seed), a start and a goal in different rooms whose ground-truth
geodesic distance is 8-15 m, the TurtleBot2 with its Kinect, FinderMaps' occupancy map updated at
2.5 Hz from the depth frames (odometry-posed), and the Navigator (global planner + dynamic-window
controller + recoveries, the twin's ``turtlebot2_navigation`` profile) at 10 Hz, driven through the
agent's ``DriveLoop``: a bumper contact is backed off, marked in the map (``BumperLayer``) and the
goal is re-sent when the back-off ends, as the agent does. Success: within 0.5 m of the goal (true
pose) before the time limit. ``benchmarks/bench_pointnav.py`` runs 40 of them; a test runs a few.
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass

import numpy as np

from finder.agent.drive import CommandSource, DriveConfig, DriveLoop
from finder.agent.navigation import NavStep, PlannedNavigator, PlannerName, make_planner, turtlebot2_navigation
from finder.footprint import TURTLEBOT2
from finder.mapping.grid import GridSpec, OccupancyGrid
from finder.mapping.maps import FinderMaps
from finder.perception.text_embedders import HashingEmbedder
from finder.planning.costmap import CostmapConfig, build_costmap
from finder.planning.navigator import NavState
from finder.types import OdometryReading, Pose2D
from twin.evaluation.sampler import draw_point_goal
from twin.sim.kinect_config import KinectConfig
from twin.sim.occlusion import attach_culler
from twin.sim.robot import TurtleBot2
from twin.sim.robot_config import TurtleBot2Config
from twin.sim.sim_config import SimConfig
from twin.sim.simulation import Simulation
from twin.sim.world_builder import spawn_world
from worlds.assets.catalog import load_catalog
from worlds.generator import generate_world
from worlds.model import World
from worlds.occupancy import ground_truth_grid

GOAL_RADIUS_M = 0.5
TICKS_PER_MAP_UPDATE = 4


@dataclass(frozen=True)
class Trial:
    success: bool
    contacts: int
    path_m: float
    geodesic_m: float
    sim_s: float
    wall_s: float


def pick_start_goal(seed: int) -> tuple[World, Pose2D, tuple[float, float], float] | None:
    """A world, start and goal 8-15 m apart (geodesic: in different rooms), or None if the house has none."""
    catalog = load_catalog("primitive")
    world = generate_world(seed, None, catalog)
    truth = ground_truth_grid(world)
    costmap = build_costmap(truth, CostmapConfig(inflation_radius_m=TURTLEBOT2.endpoint_inflation_m))  # room to turn
    picked = draw_point_goal(costmap, np.random.default_rng(seed), 8.0, 15.0)
    return None if picked is None else (world, *picked)


def _on(nav: PlannedNavigator, grid: OccupancyGrid) -> CommandSource:
    """The navigator stepped on ``grid`` as the drive loop's command source."""

    def step(odom: OdometryReading, now_s: float) -> NavStep:
        return nav.step(odom, grid, now_s)

    return step


def run_trial(seed: int, planner_name: PlannerName = "astar", time_limit_s: float = 150.0) -> Trial | None:
    """One seeded trial (None when the house has no start/goal pair 8-15 m apart)."""
    picked = pick_start_goal(seed)
    if picked is None:
        return None
    world, start, goal, geodesic = picked
    wall0 = time.perf_counter()
    with Simulation(SimConfig(renderer="tiny")) as sim:
        spawned = spawn_world(world, sim.client_id, catalog=load_catalog("primitive"))
        robot = TurtleBot2(sim, np.random.default_rng(seed), start,
                           TurtleBot2Config(kinect=KinectConfig(width_px=320, height_px=240)),
                           frozenset(spawned.floor_body_ids))
        attach_culler(robot.kinect, spawned)
        x0, y0, x1, y1 = world.bounds
        maps = FinderMaps(GridSpec.from_bounds(x0 - 1, y0 - 1, x1 + 1, y1 + 1, 0.05), HashingEmbedder(), ())
        nav = PlannedNavigator.build(make_planner(planner_name, np.random.default_rng(seed)),
                                     turtlebot2_navigation(), on_clear=maps.occupancy.clear_disc)
        nav.set_goal(goal)
        driver = DriveLoop(robot, DriveConfig())  # as the agent: back off a contact, mark it, replan
        path = [robot.ground_truth_pose()]
        success = False
        grid = maps.occupancy_grid()
        for tick in itertools.count():
            if tick * robot.control_period_s >= time_limit_s:
                break
            if tick % TICKS_PER_MAP_UPDATE == 0:
                maps.update(robot.capture(), [], np.zeros(0, dtype=np.float32), footprint=robot.odometry().pose)
                grid = driver.bumper_layer.overlay(maps.occupancy_grid(), robot.now_s())
            out = driver.tick(_on(nav, grid))
            if out.bumped:  # the contact is an obstacle the Kinect did not see: plan around it after backing off
                grid = driver.bumper_layer.overlay(maps.occupancy_grid(), out.stamp_s)
                nav.clear_goal()
            if out.backoff_ended:
                nav.set_goal(goal)
            path.append(robot.ground_truth_pose())
            if math.hypot(path[-1].x_m - goal[0], path[-1].y_m - goal[1]) <= GOAL_RADIUS_M:
                success = True
                break
            if out.nav is not None and out.nav.phase is NavState.FAILED:
                nav.set_goal(goal)  # a typed failure: try again with the map as it is now
        length = sum(a.distance_to(b) for a, b in itertools.pairwise(path))
        return Trial(success, robot.contact_ticks, length, geodesic, sim.time_s, time.perf_counter() - wall0)
