"""Occlusion culling leaves the Kinect's image, depth and segmentation exactly as they were."""

from __future__ import annotations

import math

import numpy as np
import pybullet as pb
import pytest

from finder.types import Pose2D
from twin.sim.kinect_config import KinectConfig
from twin.sim.occlusion import OcclusionCuller, attach_culler
from twin.sim.robot import TurtleBot2
from twin.sim.robot_config import TurtleBot2Config
from twin.sim.simulation import Simulation
from twin.sim.world_builder import spawn_world
from worlds.assets.catalog import load_catalog
from worlds.generator import generate_world
from worlds.occupancy import random_free_poses

pytestmark = pytest.mark.sim


def _poses(world_seed: int, n: int) -> list[Pose2D]:
    """Random free poses, and every door's centre at a random heading (a camera in a doorway)."""
    world = generate_world(world_seed, None, load_catalog("primitive"))
    rng = np.random.default_rng(world_seed)
    poses = random_free_poses(world, n, rng)
    poses += [Pose2D(d.center_x_m, d.center_y_m, float(rng.uniform(-math.pi, math.pi))) for d in world.doors]
    return poses


@pytest.mark.parametrize("world_seed", [0, 3])
def test_culled_frames_are_identical_to_full_ones(sim: Simulation, world_seed: int) -> None:
    world = generate_world(world_seed, None, load_catalog("primitive"))
    spawned = spawn_world(world, sim.client_id, catalog=load_catalog("primitive"))
    poses = _poses(world_seed, 24)
    kinect = KinectConfig(width_px=160, height_px=120).noiseless()
    robot = TurtleBot2(sim, np.random.default_rng(0), poses[0], TurtleBot2Config(kinect=kinect),
                       frozenset(spawned.floor_body_ids))
    attach_culler(robot.kinect, spawned)
    culler = robot.kinect.culler
    assert isinstance(culler, OcclusionCuller)
    colours = {b: pb.getVisualShapeData(b, physicsClientId=sim.client_id) for b in spawned.wall_body_ids}
    hidden = []
    for pose in poses:
        robot.reset(pose)
        robot.kinect.culler = culler
        culled = robot.capture_with_truth()
        hidden.append(culler.hidden_count)
        culler.show_all()
        robot.kinect.culler = None
        full = robot.capture_with_truth()
        assert np.array_equal(culled.frame.rgb, full.frame.rgb)
        assert np.array_equal(culled.frame.depth_m, full.frame.depth_m)
        assert np.array_equal(culled.body_ids, full.body_ids)
        assert np.array_equal(culled.link_ids, full.link_ids)
    # Not vacuous: most frames hide part of the house; every colour comes back as it was.
    assert sum(h > 0 for h in hidden) >= len(poses) // 2
    assert {b: pb.getVisualShapeData(b, physicsClientId=sim.client_id) for b in spawned.wall_body_ids} == colours


def test_culling_is_off_when_the_config_asks(sim: Simulation) -> None:
    world = generate_world(0, None, load_catalog("primitive"))
    spawned = spawn_world(world, sim.client_id, catalog=load_catalog("primitive"))
    config = TurtleBot2Config(kinect=KinectConfig(width_px=160, height_px=120, occlusion_culling=False))
    robot = TurtleBot2(sim, np.random.default_rng(0), _poses(0, 1)[0], config, frozenset(spawned.floor_body_ids))
    attach_culler(robot.kinect, spawned)
    assert robot.kinect.culler is None
