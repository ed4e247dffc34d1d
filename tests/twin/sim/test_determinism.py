"""Same seed and commands -> identical poses and frames, step for step (docs/design.md rule 5)."""

from __future__ import annotations

import numpy as np
import pytest

from finder.types import Pose2D, VelocityCommand
from twin.sim.kinect_config import KinectConfig
from twin.sim.odometry import OdometryNoiseConfig
from twin.sim.robot_config import TurtleBot2Config
from twin.sim.scenery import add_box
from twin.sim.sim_config import SimConfig
from twin.sim.simulation import Simulation

from .helpers import make_robot

pytestmark = pytest.mark.sim

COMMANDS = [VelocityCommand(0.3, 0.0)] * 8 + [VelocityCommand(0.2, 0.8)] * 8 + [VelocityCommand(0.0, -1.0)] * 4


def rollout(seed: int) -> tuple[list[tuple[Pose2D, Pose2D]], list[np.ndarray]]:
    config = TurtleBot2Config(
        odometry_noise=OdometryNoiseConfig.kobuki_like(), kinect=KinectConfig(width_px=160, height_px=120)
    )
    with Simulation(SimConfig(renderer="tiny")) as sim:
        robot = make_robot(sim, seed=seed, config=config)
        add_box(sim, (2.0, 0.5, 0.5), (0.2, 0.2, 0.5), (0.8, 0.2, 0.2, 1.0))
        poses, depths = [], []
        for command in COMMANDS:
            robot.command_velocity(command)
            robot.tick()
            poses.append((robot.ground_truth_pose(), robot.odometry().pose))
            depths.append(robot.capture().depth_m)
        return poses, depths


def test_same_seed_same_episode() -> None:
    poses_a, depths_a = rollout(11)
    poses_b, depths_b = rollout(11)
    assert poses_a == poses_b
    assert all(np.array_equal(a, b) for a, b in zip(depths_a, depths_b, strict=True))
    poses_c, depths_c = rollout(12)
    assert [p[1] for p in poses_c] != [p[1] for p in poses_a]  # odometry noise differs with the seed
    assert not all(np.array_equal(a, c) for a, c in zip(depths_a, depths_c, strict=True))
