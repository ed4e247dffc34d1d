"""Kinect frames in furnished houses with occlusion culling off and on, in the same run.

Run: .venv/bin/python benchmarks/bench_render.py [--worlds 6] [--poses 30] [--kinect 320x240] [--assets sh3d]

The robot is placed at random free poses of generated houses and takes a noise-free frame
(TinyRenderer) without and with culling at each; the script prints the time per frame off and on, the ratio, how
many bodies the culler hid, and counts the culled frames that differ from their full render (depth
and segmentation; RGB). With real furniture meshes TinyRenderer's RGB is not repeatable to the
last level even without culling: two renders of the same state differed at one pixel in 1 of 30
frames here, so an RGB count there is the renderer's, not the culler's.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from twin.sim.kinect import KinectCapture
from twin.sim.kinect_config import KinectConfig
from twin.sim.occlusion import OcclusionCuller, attach_culler
from twin.sim.robot import TurtleBot2
from twin.sim.robot_config import TurtleBot2Config
from twin.sim.sim_config import SimConfig
from twin.sim.simulation import Simulation
from twin.sim.world_builder import BuilderConfig, spawn_world
from worlds.assets.catalog import AssetSource, load_catalog
from worlds.generator import generate_world
from worlds.occupancy import random_free_poses


def _same(a: KinectCapture, b: KinectCapture) -> tuple[bool, bool]:
    """(depth and segmentation equal, RGB equal)."""
    geometry = np.array_equal(a.frame.depth_m, b.frame.depth_m) and np.array_equal(a.body_ids, b.body_ids)
    return geometry, np.array_equal(a.frame.rgb, b.frame.rgb)


def one_world(
    seed: int, n_poses: int, kinect: KinectConfig, assets: AssetSource
) -> tuple[float, float, list[int], tuple[int, int]]:
    """(ms a frame off, ms a frame on, bodies hidden per frame, frames whose (depth or ids, RGB) differ)."""
    catalog = load_catalog(assets)
    world = generate_world(seed, None, catalog)
    rng = np.random.default_rng(seed)
    poses = random_free_poses(world, n_poses, rng)
    with Simulation(SimConfig(renderer="tiny")) as sim:
        spawned = spawn_world(world, sim.client_id, BuilderConfig(asset_source=assets), catalog)
        robot = TurtleBot2(sim, rng, poses[0], TurtleBot2Config(kinect=kinect), frozenset(spawned.floor_body_ids))
        attach_culler(robot.kinect, spawned)
        culler = robot.kinect.culler
        assert isinstance(culler, OcclusionCuller)
        frames: dict[bool, list[KinectCapture]] = {False: [], True: []}
        seconds = {False: 0.0, True: 0.0}
        hidden = []
        robot.capture_with_truth()  # warm-up: buffers, compiled noise passes
        for pose in poses:  # off and on in turn at each pose: the machine's drift falls on both
            robot.reset(pose)
            for on in (False, True):
                robot.kinect.culler = culler if on else None
                if not on:
                    culler.show_all()
                t0 = time.perf_counter()
                frames[on].append(robot.capture_with_truth())
                seconds[on] += time.perf_counter() - t0
                if on:
                    hidden.append(culler.hidden_count)
        same = [_same(a, b) for a, b in zip(frames[False], frames[True], strict=True)]
        differ = (sum(not g for g, _ in same), sum(not c for _, c in same))
        return 1000 * seconds[False] / n_poses, 1000 * seconds[True] / n_poses, hidden, differ


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--worlds", type=int, default=6)
    parser.add_argument("--poses", type=int, default=30)
    parser.add_argument("--kinect", default="320x240")
    parser.add_argument("--assets", default="primitive", choices=("primitive", "sh3d"), help="sh3d: real furniture")
    args = parser.parse_args()
    width, height = (int(v) for v in args.kinect.split("x"))
    kinect = KinectConfig(width_px=width, height_px=height).noiseless()
    off, on, hidden, differ = [], [], [], [0, 0]
    for seed in range(args.worlds):
        a, b, h, d = one_world(seed, args.poses, kinect, args.assets)
        off.append(a)
        on.append(b)
        hidden += h
        differ = [differ[0] + d[0], differ[1] + d[1]]
        print(f"  world {seed}: {a:5.1f} ms off, {b:5.1f} ms on, {statistics.mean(h):4.1f} bodies hidden")
    n = args.worlds * args.poses
    print(f"Kinect {width}x{height}, TinyRenderer, {n} frames in {args.worlds} houses ({args.assets} furniture):")
    print(f"  culling off {statistics.mean(off):.1f} ms, on {statistics.mean(on):.1f} ms a frame: "
          f"x{statistics.mean(off) / statistics.mean(on):.2f}")
    print(f"  bodies hidden per frame: mean {statistics.mean(hidden):.1f}")
    print(f"  frames unlike the full render: {differ[0]} in depth or segmentation, {differ[1]} in RGB")


if __name__ == "__main__":
    main()
