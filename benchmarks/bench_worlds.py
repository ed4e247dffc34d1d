"""World generation time, PyBullet load time and Kinect FPS (furnished vs empty; real vs fallback).

    .venv/bin/python benchmarks/bench_worlds.py [--seeds 20] [--frames 10] [--cache-dir DIR]

Prints medians over the seeds. The first real-asset load converts models into the cache
(reported separately as the cold load); later loads read the cache.
"""

from __future__ import annotations

import argparse
import statistics
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from finder.geometry import look_at_camera_pose
from twin.sim.kinect import Kinect
from twin.sim.kinect_config import KinectConfig
from twin.sim.sim_config import SimConfig
from twin.sim.simulation import Simulation
from twin.sim.world_builder import BuilderConfig, spawn_world
from worlds.assets.cache import DEFAULT_CACHE_DIR, AssetCacheConfig
from worlds.assets.catalog import AssetCatalog, load_catalog, primitive_catalog
from worlds.generator import GeneratorConfig, generate_world
from worlds.model import World


def _median_ms(samples: list[float]) -> str:
    return f"{1000 * statistics.median(samples):8.1f} ms (min {1000 * min(samples):.1f}, max {1000 * max(samples):.1f})"


def bench_generation(seeds: range, catalog: AssetCatalog, layout: str) -> tuple[list[World], list[float]]:
    worlds, times = [], []
    for seed in seeds:
        t0 = time.perf_counter()
        worlds.append(generate_world(seed, GeneratorConfig(layout=layout), catalog))  # type: ignore[arg-type]
        times.append(time.perf_counter() - t0)
    return worlds, times


def bench_load(worlds: list[World], config: BuilderConfig, catalog: AssetCatalog) -> list[float]:
    times = []
    for world in worlds:
        with Simulation(SimConfig()) as sim:
            t0 = time.perf_counter()
            spawn_world(world, sim.client_id, config, catalog)
            times.append(time.perf_counter() - t0)
    return times


def _camera_in(world: World) -> np.ndarray:
    room = max(world.rooms, key=lambda r: r.area_m2)
    x0, y0, x1, y1 = room.bounds
    eye = np.array([x0 + 0.4, y0 + 0.4, 0.3])
    target = np.array([(x0 + x1) / 2, (y0 + y1) / 2, 0.3])
    return look_at_camera_pose(eye, target)


def bench_fps(world: World, config: BuilderConfig, catalog: AssetCatalog, frames: int) -> tuple[float, str]:
    with Simulation(SimConfig()) as sim:
        spawn_world(world, sim.client_id, config, catalog)
        kinect = Kinect(sim, KinectConfig(), np.random.default_rng(0))
        T = _camera_in(world)
        kinect.capture(T, 0.0)  # warm-up
        t0 = time.perf_counter()
        for k in range(frames):
            kinect.capture(T, k / 30.0)
        return frames / (time.perf_counter() - t0), sim.renderer.name


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--frames", type=int, default=10)
    parser.add_argument("--cache-dir", type=Path, default=DEFAULT_CACHE_DIR)
    args = parser.parse_args()
    seeds = range(args.seeds)
    real = load_catalog("auto")
    libraries: list[tuple[str, AssetCatalog, BuilderConfig]] = [
        ("fallback", primitive_catalog(), BuilderConfig("primitive", AssetCacheConfig(args.cache_dir)))]
    if real.has_real_assets:
        libraries.append(("real", real, BuilderConfig("sh3d", AssetCacheConfig(args.cache_dir))))
    else:
        print("sweethome3d-furniture not installed: real-asset rows skipped")
    for name, catalog, config in libraries:
        worlds, gen = bench_generation(seeds, catalog, "semantic")
        _, gen_shuffled = bench_generation(seeds, catalog, "shuffled")
        n_objects = statistics.median(len(w.objects) for w in worlds)
        area = statistics.median(w.area_m2 for w in worlds)
        print(f"[{name}] {len(worlds)} houses, median {n_objects:.0f} objects, {area:.0f} m^2")
        print(f"[{name}] generate semantic   {_median_ms(gen)}")
        print(f"[{name}] generate shuffled   {_median_ms(gen_shuffled)}")
        cold = bench_load(worlds[:1], config, catalog)
        print(f"[{name}] pybullet load, first house (cold cache) {1000 * cold[0]:8.1f} ms")
        print(f"[{name}] pybullet load       {_median_ms(bench_load(worlds, config, catalog))}")
        fps_full, renderer = bench_fps(worlds[0], config, catalog, args.frames)
        fps_empty, _ = bench_fps(replace(worlds[0], objects=()), config, catalog, args.frames)
        print(f"[{name}] kinect 640x480 ({renderer}): furnished {fps_full:6.1f} FPS, empty rooms {fps_empty:6.1f} FPS")


if __name__ == "__main__":
    main()
