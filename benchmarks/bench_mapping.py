"""Benchmark of one FinderMaps update and its parts (median ms over a sweep of frames).

Scene: a furnished 8 x 6 m room (analytic depth, 320 x 240 Kinect-like frames, 4 m range),
map 20 x 20 m at 5 cm, L = 30 scene categories (5 detections per frame), K = 3 and K = 8.
Run: .venv/bin/python benchmarks/bench_mapping.py
"""

from __future__ import annotations

import math
import statistics
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from finder.mapping.cooccurrence import oto_scores
from finder.mapping.fusion import FusionConfig, fuse
from finder.mapping.grid import GridSpec
from finder.mapping.maps import FinderMaps
from finder.mapping.projection import DepthProjector
from finder.mapping.visibility import compute_visibility
from finder.types import Detection, Pose2D, RgbdFrame
from tests.finder.mapping.scenes import Box, camera_pose, detections, frame, wall_x, wall_y

N_LABELS = 30


class HashEmbedder:
    """Deterministic unit vectors per text (stands in for MiniLM; cost is not measured here)."""

    def embed(self, texts: Sequence[str]) -> np.ndarray:
        out = np.stack([np.random.default_rng(sum(map(ord, t))).normal(size=32) for t in texts])
        return (out / np.linalg.norm(out, axis=1, keepdims=True)).astype(np.float32)


def scene() -> list[Box]:
    rng = np.random.default_rng(7)
    boxes = [wall_x(-4.025, -3.025, 3.025), wall_x(4.025, -3.025, 3.025)]
    boxes += [wall_y(-3.025, -4.025, 4.025), wall_y(3.025, -4.025, 4.025)]
    for i in range(12):
        x, y = rng.uniform(-3.5, 3.5), rng.uniform(-2.5, 2.5)
        if math.hypot(x, y) < 1.0:
            continue
        s = rng.uniform(0.3, 0.8)
        boxes.append(Box(x, x + s, y, y + s, 0.0, rng.uniform(0.4, 1.2), f"object{i % N_LABELS}"))
    return boxes


def frames(n: int) -> list[tuple[RgbdFrame, list[Detection]]]:
    boxes = scene()
    out = []
    for k in range(n):
        T = camera_pose(0.5 * math.cos(k / 5), 0.5 * math.sin(k / 5), 2.0 * math.pi * k / n)
        out.append((frame(boxes, T), detections(boxes, T)[:5]))
    return out


def median_ms(fn: Callable[[], object], repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(times)


class Stopwatch:
    """Collects durations per named part (milliseconds)."""

    def __init__(self) -> None:
        self.times: dict[str, list[float]] = {}

    @contextmanager
    def part(self, name: str) -> Iterator[None]:
        t0 = time.perf_counter()
        yield
        self.times.setdefault(name, []).append((time.perf_counter() - t0) * 1e3)


def run(k: int, data: list[tuple[RgbdFrame, list[Detection]]]) -> dict[str, float]:
    targets = [f"target{j}" for j in range(k)]
    maps = FinderMaps(GridSpec.centered(20.0, 20.0), HashEmbedder(), targets)
    maps.semantic.add_labels([f"object{i}" for i in range(N_LABELS)])
    scores = np.linspace(0.2, 0.8, k).astype(np.float32)
    for f, d in data:  # warm up: fills the map and the embedding cache
        maps.update(f, d, scores)
    sw = Stopwatch()
    projector = DepthProjector(maps.config.pixel_stride)
    for f, d in data:
        with sw.part("update (total)"):
            maps.update(f, d, scores)
        with sw.part("  project depth"):
            proj = projector.project(f)
        with sw.part("  obstacle hits"):
            obstacle, hits = maps.occupancy.obstacle_hits(proj)
        with sw.part("  FOV ray-cast + cone"):
            vis = compute_visibility(maps.spec, proj, obstacle, hits, maps.config.visibility)
        with sw.part("  occupancy integrate"):
            maps.occupancy.integrate(vis)
        with sw.part("  semantic update"):
            maps.semantic.update(proj, d, vis)
        with sw.part("  StO Eq.2-4"):
            maps.scene.update(vis.flat_index, vis.cone, scores)
    win = maps.occupancy.explored_window()
    pose = Pose2D(0.0, 0.0, 0.0)
    out = {name: statistics.median(v) for name, v in sw.times.items()}
    out["OtO Eq.5 (explored box)"] = median_ms(lambda: maps.oto(win), 20)
    out["unified Eq.6 (incl. OtO)"] = median_ms(maps.unified, 20)
    out["frontiers (incl. unified)"] = median_ms(lambda: maps.frontiers(pose), 20)
    out["inflated obstacles"] = median_ms(maps.occupancy.inflated_obstacles, 20)
    out["update + frontiers"] = out["update (total)"] + out["frontiers (incl. unified)"]
    out.update(whole_map_explored(k))
    return out


def whole_map_explored(k: int) -> dict[str, float]:
    """Decision-time cost once all 400 x 400 cells are explored (random evidence and values)."""
    rng = np.random.default_rng(0)
    semantic = rng.random((N_LABELS, 400, 400)).astype(np.float32)
    W = rng.uniform(-1.0, 1.0, (N_LABELS, k)).astype(np.float32)
    sto = rng.random((k, 400, 400)).astype(np.float32)
    weights = np.ones(k, dtype=np.float32)
    oto = oto_scores(semantic, W)
    return {
        "whole map: OtO Eq.5": median_ms(lambda: oto_scores(semantic, W), 15),
        "whole map: fusion Eq.6": median_ms(lambda: fuse(sto, oto, weights, FusionConfig()), 15),
    }


def main() -> None:
    data = frames(60)
    print("FinderMaps benchmark: 320x240 depth, stride 2, 20x20 m at 5 cm, L=30, median ms")
    results = {k: run(k, data) for k in (3, 8)}
    print(f"{'part':32s} {'K=3':>8s} {'K=8':>8s}")
    for name in results[3]:
        print(f"{name:32s} {results[3][name]:8.2f} {results[8][name]:8.2f}")


if __name__ == "__main__":
    main()
