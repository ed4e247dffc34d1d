"""Decision steps per second of whole Finder episodes, by stage, and the process-pool speed-up.

Run: .venv/bin/python benchmarks/bench_episode.py [--episodes 4] [--repeats 3] [--kinect 320x240] [--pool]
     .venv/bin/python benchmarks/bench_episode.py --detector ssd   # the real detector on the pixels
     .venv/bin/python benchmarks/bench_episode.py --detector yolo --weights yolo11n.onnx  # a local YOLO export

Stages are timed by wrapping the methods each stage runs (in this script only): render (Kinect
capture), perception (the GT semantic camera, or the real detector with its depth masks), scene
scoring, maps (update), frontiers (unified map + extraction), navigation (global planning + DWA,
per control tick), physics (control ticks). With a real detector the houses have real furniture and
the frames come from EGL, as in ``finder bench --detector ssd``.
``--pool`` also runs the same episodes serially and with 2 worker processes and prints the ratio.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from collections import defaultdict
from collections.abc import Callable
from pathlib import Path
from typing import Any

from threadpoolctl import threadpool_limits

from finder.agent.navigation import PlannedNavigator
from finder.mapping.maps import FinderMaps
from finder.perception.coco_ssd import CocoSsdDetector
from finder.perception.open_vocab import YoloOnnxDetector
from finder.perception.scene_scorer import CaptionSceneScorer
from twin.config_files import override
from twin.episode.config import EpisodeConfig, perception_settings
from twin.episode.detector_names import REAL_DETECTORS
from twin.episode.run import run_episode
from twin.sim.kinect_config import KinectConfig
from twin.sim.robot import TurtleBot2
from twin.sim.semantic_camera import SemanticCamera

STAGES: dict[str, tuple[tuple[type, str], ...]] = {
    "render": ((TurtleBot2, "capture_with_truth"),),
    "perception": ((SemanticCamera, "detect"), (CocoSsdDetector, "detect"), (YoloOnnxDetector, "detect")),
    "scene scoring": ((CaptionSceneScorer, "score"),),
    "maps": ((FinderMaps, "update"),),
    "frontiers": ((FinderMaps, "frontiers"),),
    "navigation": ((PlannedNavigator, "step"),),
    "physics": ((TurtleBot2, "tick"),),
}


def instrument(totals: dict[str, float]) -> None:
    for stage, (cls, name) in ((s, m) for s, methods in STAGES.items() for m in methods):
        original: Callable[..., Any] = getattr(cls, name)

        def timed(*args: Any, _f: Callable[..., Any] = original, _s: str = stage, **kwargs: Any) -> Any:
            t0 = time.perf_counter()
            try:
                return _f(*args, **kwargs)
            finally:
                totals[_s] += time.perf_counter() - t0

        setattr(cls, name, timed)


def configs(episodes: int, kinect: tuple[int, int], detector: str = "perfect", weights: Path | None = None
            ) -> list[EpisodeConfig]:
    camera = KinectConfig(width_px=kinect[0], height_px=kinect[1])
    brought = perception_settings(detector)  # a real detector: real furniture and EGL, as finder bench runs it
    if weights is not None:
        brought["perception.yolo_weights"] = str(weights.absolute())
    return [override(EpisodeConfig(), {"world.seed": w, "robot.turtlebot.kinect": camera,
                                       "perception.detector": detector, **brought})
            for w in range(episodes)]


def by_stage(episodes: int, kinect: tuple[int, int], repeats: int, detector: str = "perfect",
             weights: Path | None = None) -> None:
    totals: dict[str, float] = defaultdict(float)
    instrument(totals)
    # warm-up: models, the asset cache, imports, compilation
    run_episode(override(configs(1, (160, 120), detector, weights)[0], {"task.max_decision_steps": 20}))
    totals.clear()
    steps, wall, rates = 0, 0.0, []
    with threadpool_limits(limits=1):
        for _ in range(repeats):
            run_steps, run_wall = 0, 0.0
            for config in configs(episodes, kinect, detector, weights):
                result = run_episode(config)
                run_steps += result.decision_steps
                run_wall += result.wall_time_s
            rates.append(run_steps / run_wall)
            steps, wall = steps + run_steps, wall + run_wall
    print(f"Finder, {episodes} episodes, Kinect {kinect[0]}x{kinect[1]}, detector {detector}:")
    for k, rate in enumerate(rates, start=1):
        print(f"  run {k}: {steps // repeats} decision steps, {rate:.1f} decision steps/s")
    if repeats > 1:
        print(f"  median {statistics.median(rates):.1f}, slowest {min(rates):.1f} decision steps/s")
    print(f"  per decision step, by stage (ms, over all {repeats} runs):")
    for stage in STAGES:
        print(f"    {stage:14s} {1000.0 * totals[stage] / steps:7.2f}")
    other = wall - sum(totals.values())
    print(f"    {'other':14s} {1000.0 * other / steps:7.2f}  (world generation, spawning, agent logic)")


def pool_speedup(episodes: int, kinect: tuple[int, int]) -> None:
    from twin.trials.execution import TrialTask
    from twin.trials.runner import RunnerConfig, run_trials
    from twin.trials.twin_tasks import run_twin_episode

    tasks = [TrialTask(f"w{c.world.seed}", "finder", payload=c) for c in configs(episodes, kinect)]
    seconds = {}
    for backend, workers in (("serial", 1), ("process", 2)):
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            run_trials(tasks, run_twin_episode, Path(tmp) / "r.jsonl",
                       RunnerConfig(backend=backend, workers=workers, show_progress=False))  # type: ignore[arg-type]
            seconds[backend] = time.perf_counter() - t0
    print(f"process pool, {episodes} episodes: serial {seconds['serial']:.1f} s, 2 workers {seconds['process']:.1f} s, "
          f"speed-up x{seconds['serial'] / seconds['process']:.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--episodes", type=int, default=4)
    parser.add_argument("--kinect", default="320x240")
    parser.add_argument("--repeats", type=int, default=1, help="run the episodes this many times (machine variance)")
    parser.add_argument("--pool", action="store_true", help="also measure the 2-worker pool speed-up")
    parser.add_argument("--detector", choices=("perfect", *REAL_DETECTORS), default="perfect")
    parser.add_argument("--weights", type=Path, help="the YOLO ONNX file of --detector yolo")
    args = parser.parse_args()
    if (args.detector == "yolo") != (args.weights is not None):
        parser.error("--detector yolo needs --weights FILE.onnx, and only it takes them")
    width, height = (int(v) for v in args.kinect.split("x"))
    if args.pool:
        pool_speedup(args.episodes, (width, height))  # before instrumenting: workers import afresh anyway
    by_stage(args.episodes, (width, height), max(1, args.repeats), args.detector, args.weights)
    sys.stdout.flush()


if __name__ == "__main__":
    main()
