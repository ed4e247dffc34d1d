"""The scene of one episode, shared by the episode runner (``twin.episode.run``) and the Gymnasium env.

``build_scene`` is pure (no simulator): the seeded world, its ground-truth grid and costmap, the
start pose, the targets (each with at least one instance whose goal region is reachable from the
start) and the optimal route of MSPL. ``spawn_scene`` puts it into a ``Simulation``: the world,
a ``TurtleBot2`` at the start and the ground-truth semantic camera.

Seeds: ``SeedSequence([world_seed, seed]).spawn(6)`` gives, in order, the start, target, robot,
camera, planner and method streams; the scene draws the first two and keeps the rest.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from finder.errors import ConfigError
from finder.planning.costmap import Costmap, CostmapConfig, build_costmap
from finder.types import Pose2D
from twin.episode.config import episode_seeds
from twin.episode.detector_names import REAL_DETECTORS
from twin.episode.evaluated_robot import SegmentationCamera
from twin.episode.perception import check_real_furniture, ground_truth_camera
from twin.evaluation.found import FoundJudge
from twin.evaluation.route import OptimalRoute, optimal_route
from twin.evaluation.sampler import draw_start, draw_targets, reachable_instances
from twin.sim.occlusion import attach_culler
from twin.sim.robot import TurtleBot2
from twin.sim.simulation import Simulation
from twin.sim.world_builder import BuilderConfig, SpawnedWorld, spawn_world
from worlds.assets.catalog import AssetCatalog, load_catalog
from worlds.generator import generate_world
from worlds.io import load_world, world_digest
from worlds.model import World
from worlds.occupancy import ground_truth_grid
from worlds.presets import preset_path

if TYPE_CHECKING:
    from finder.mapping.grid import OccupancyGrid
    from twin.episode.config import EpisodeConfig, WorldConfig


@dataclass(frozen=True)
class EpisodeScene:
    """Everything of an episode decided before the simulator starts (see the module docstring)."""

    world: World
    catalog: AssetCatalog
    truth: OccupancyGrid  # the ground-truth occupancy grid of the world
    costmap: Costmap  # ``truth`` inflated by the robot radius
    start: Pose2D
    targets: tuple[str, ...]
    reachable: Mapping[str, tuple[int, ...]]  # category -> indices in world.objects with a reachable goal region
    route: OptimalRoute | None  # None unless config.evaluation.compute_optimal
    success_distance_m: float
    robot_seed: np.random.SeedSequence
    camera_seed: np.random.SeedSequence
    planner_seed: np.random.SeedSequence
    method_seed: np.random.SeedSequence

    @functools.cached_property
    def judge(self) -> FoundJudge:  # built once: the Gymnasium env asks it at every step
        return FoundJudge(self.world, self.reachable, self.success_distance_m)

    def route_length_m(self, targets: tuple[str, ...]) -> float:
        """l of the optimal route through ``targets`` (a subset of the episode's, e.g. those found for PPL);
        NaN unless the scene computed its optimal route."""
        if self.route is None:
            return math.nan
        if set(targets) == set(self.targets):
            return self.route.length_m
        start = (self.start.x_m, self.start.y_m)
        return optimal_route(self.world, self.costmap, start, targets, self.success_distance_m).length_m


@dataclass(frozen=True)
class SpawnedScene:
    """The scene in a simulator: the spawned world, the robot at the start and the GT semantic camera."""

    spawned: SpawnedWorld
    robot: TurtleBot2
    camera: SegmentationCamera


def episode_world(config: WorldConfig, catalog: AssetCatalog) -> World:
    """The world of an episode: its file (or the shipped preset's), else the generated house of its seed."""
    if config.file is not None or config.preset is not None:
        world = load_world(Path(config.file) if config.file is not None else preset_path(str(config.preset)))
    else:
        world = generate_world(config.seed, config.generator, catalog)
    if config.digest is not None and world_digest(world) != config.digest:
        raise ConfigError(
            f"world {config.name} is not the one its episode dataset recorded (digest {world_digest(world)}, "
            f"dataset {config.digest}): the generator, its settings, the file or the assets differ, so the episode "
            "would not compare; run the dataset's version or make a new dataset"
        )
    return world


def build_scene(config: EpisodeConfig) -> EpisodeScene:
    catalog = load_catalog(config.world.assets)
    world = episode_world(config.world, catalog)
    start_seq, target_seq, robot_seq, camera_seq, planner_seq, method_seq = episode_seeds(config)
    truth = ground_truth_grid(world)
    costmap = build_costmap(truth, CostmapConfig(inflation_radius_m=config.method.navigator.costmap.inflation_radius_m))
    task, evaluation = config.task, config.evaluation
    start = task.start or draw_start(costmap, task.start_clearance_m, np.random.default_rng(start_seq))
    if task.start is not None and not _free(costmap, start):
        raise ConfigError(f"the start ({start.x_m:.2f}, {start.y_m:.2f}) lies in an obstacle, within "
                          f"{costmap.config.inflation_radius_m} m of one or outside world {config.world.name}")
    reachable = reachable_instances(world, costmap, start, evaluation.success_distance_m)
    world_name = f"world {config.world.name}"
    targets = draw_targets(reachable, task.n_targets, task.targets, task.target_pool,
                           np.random.default_rng(target_seq), world_name)
    route = None
    if evaluation.compute_optimal:
        route = optimal_route(world, costmap, (start.x_m, start.y_m), targets, evaluation.success_distance_m)
    return EpisodeScene(
        world, catalog, truth, costmap, start, targets, reachable, route, evaluation.success_distance_m,
        robot_seq, camera_seq, planner_seq, method_seq,
    )


def _free(costmap: Costmap, pose: Pose2D) -> bool:
    row, col = costmap.spec.world_to_cell(pose.x_m, pose.y_m)
    return not bool(costmap.blocked_at_cells(row, col))


def spawn_scene(sim: Simulation, scene: EpisodeScene, config: EpisodeConfig, segmentation: bool | None = None
                ) -> SpawnedScene:
    """``segmentation``: whether the Kinect renders the segmentation; ``None``: unless the episode's detector
    reads pixels only (the EGL plugin draws it in a pass of its own, a third of a frame's cost; the frames are
    the same). The Gymnasium env and the detection benchmark judge by it, so they ask for it."""
    if segmentation is None:
        segmentation = config.perception.detector not in REAL_DETECTORS
    builder = BuilderConfig(asset_source=config.world.assets, real_asset_collision=config.world.real_asset_collision)
    spawned = spawn_world(scene.world, sim.client_id, builder, scene.catalog)
    robot_config = config.robot.turtlebot
    if not segmentation:
        robot_config = replace(robot_config, kinect=replace(robot_config.kinect, segmentation=False))
    robot_rng = np.random.default_rng(scene.robot_seed)
    robot = TurtleBot2(sim, robot_rng, scene.start, robot_config, frozenset(spawned.floor_body_ids))
    attach_culler(robot.kinect, spawned)
    check_real_furniture(config.perception, spawned, config.world.name)
    assets = {o.instance_id: o.asset_id for o in scene.world.objects}
    camera = ground_truth_camera(config.perception.detector, spawned.objects_by_body,
                                 np.random.default_rng(scene.camera_seed), assets)
    return SpawnedScene(spawned, robot, camera)
