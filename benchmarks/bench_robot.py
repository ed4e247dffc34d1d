"""Physics steps per second with the TurtleBot2 in an empty room, and Kinect FPS per renderer.

Run: .venv/bin/python benchmarks/bench_robot.py [--seconds 3]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from finder.types import Pose2D, VelocityCommand
from twin.sim.kinect_config import KinectConfig
from twin.sim.robot import TurtleBot2
from twin.sim.robot_config import TurtleBot2Config
from twin.sim.scenery import add_box, add_empty_room
from twin.sim.sim_config import SimConfig
from twin.sim.simulation import Simulation

RESOLUTIONS = ((640, 480), (320, 240), (160, 120))


def physics_steps_per_s(seconds: float) -> float:
    with Simulation(SimConfig(renderer="tiny")) as sim:
        floor, _ = add_empty_room(sim, 8.0, 8.0)
        robot = TurtleBot2(sim, np.random.default_rng(0), Pose2D(0, 0, 0), ground_body_ids=frozenset({floor}))
        robot.command_velocity(VelocityCommand(0.2, 0.3))
        start, steps = time.perf_counter(), 0
        while time.perf_counter() - start < seconds:
            robot.tick()
            steps += sim.config.substeps_per_control
        return steps / (time.perf_counter() - start)


def kinect_fps(renderer: str, width: int, height: int, seconds: float) -> tuple[str, float]:
    config = TurtleBot2Config(kinect=KinectConfig(width_px=width, height_px=height))
    with Simulation(SimConfig(renderer=renderer)) as sim:  # type: ignore[arg-type]
        floor, _ = add_empty_room(sim, 8.0, 8.0)
        for i in range(6):  # a few boxes so the image is not empty
            add_box(sim, (2.5, -2.0 + 0.8 * i, 0.4), (0.2, 0.2, 0.4), (0.2 + 0.1 * i, 0.4, 0.6, 1.0))
        robot = TurtleBot2(sim, np.random.default_rng(0), Pose2D(0, 0, 0), config, frozenset({floor}))
        robot.capture()  # warm-up (shader compilation, buffers)
        start, frames = time.perf_counter(), 0
        while time.perf_counter() - start < seconds:
            robot.capture()
            frames += 1
        return sim.renderer.name, frames / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seconds", type=float, default=3.0, help="measuring time per figure")
    args = parser.parse_args()
    print(f"physics steps/s (240 Hz, TurtleBot2, empty room): {physics_steps_per_s(args.seconds):,.0f}")
    print("Kinect frames/s (RGB + depth + noise + segmentation):")
    for renderer in ("egl", "tiny"):
        for width, height in RESOLUTIONS:
            name, fps = kinect_fps(renderer, width, height, args.seconds)
            print(f"  {name:4s} {width}x{height}: {fps:6.1f}")


if __name__ == "__main__":
    main()
