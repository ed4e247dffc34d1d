"""The detection benchmark: a detector on rendered twin frames against the ground-truth segmentation.

Run: .venv/bin/python benchmarks/bench_detection.py [--houses 12 --views 40 --split test --renderer egl|tiny]
     .venv/bin/python benchmarks/bench_detection.py --detector yolo --weights yolo11n.onnx  (the yolo extra)
     .venv/bin/python benchmarks/bench_detection.py --from out/detection/views.jsonl --score 0.3

Views are drawn 1-4 m from objects of the large COCO categories with a clear line of sight, in
held-out houses (the ``test`` split by default) with real Sweet Home 3D furniture, rendered by the
episode's Kinect (320x240 and the EGL renderer by default, as an episode with a real detector renders).
Per category: the instances in view (>= 2% of the image), recall at the score threshold, and false positives (the
detections of that label that matched nothing of it); then the totals, precision and the label
confusions. Every judged frame is written to ``--out`` as a JSON line, so a table at another
threshold, or the calibrated detector's fit (``benchmarks/fit_detector_model.py``), needs no
rendering. Needs the ``coco`` extra and the Debian package sweethome3d-furniture.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Iterable
from dataclasses import replace
from pathlib import Path

import cv2

from finder.perception.coco_ssd import CocoSsdConfig, CocoSsdDetector
from finder.perception.detector import Detector
from finder.perception.open_vocab import YoloOnnxDetector
from twin.episode.config import EpisodeConfig, RobotConfig, WorldConfig
from twin.episode.detection_views import JudgedView, judge_views, judgement_from_record, view_record
from twin.episode.detector_names import REAL_DETECTORS
from twin.evaluation.detection import LARGE_COCO_CATEGORIES, DetectionTally, FrameJudgement
from twin.sim.kinect_config import KinectConfig, RenderLighting
from twin.sim.robot_config import TurtleBot2Config
from twin.sim.sim_config import SimConfig
from twin.trials.splits import split_seeds


def tabulate(frames: Iterable[FrameJudgement], score: float, min_area: float) -> DetectionTally:
    tally = DetectionTally(min_area_fraction=min_area, score_threshold=score)
    for frame in frames:
        tally.add(frame)
    return tally


def print_table(tally: DetectionTally, n_views: int) -> None:
    print(f"{n_views} views; instances in view = at least {tally.min_area_fraction:.0%} of the image; "
          f"score >= {tally.score_threshold:g}")
    print(f"{'category':16s} {'in view':>8s} {'found':>6s} {'recall':>7s} {'false +':>8s}")
    names = sorted(tally.categories, key=lambda c: (c not in LARGE_COCO_CATEGORIES, c))
    for name in names:
        t = tally.categories[name]
        recall = f"{t.recall:7.1%}" if t.in_view else "      -"
        large = "*" if name in LARGE_COCO_CATEGORIES else " "
        print(f"{large}{name:15s} {t.in_view:8d} {t.detected:6d} {recall} {t.false_positives:8d}")
    found, seen = tally.recall_over(LARGE_COCO_CATEGORIES)
    all_found, all_seen = tally.recall_over(list(tally.categories))
    print(f"large COCO categories (*): recall {found}/{seen} = {found / max(seen, 1):.1%}")
    print(f"all categories in view:    recall {all_found}/{all_seen} = {all_found / max(all_seen, 1):.1%}"
          " (most have no COCO class)")
    n = tally.true_positives + tally.false_positives
    print(f"precision: {tally.true_positives}/{n} = {tally.precision:.1%}")
    if tally.confusions:
        worst = sorted(tally.confusions.items(), key=lambda kv: (-kv[1], kv[0]))[:8]
        print("confusions (true -> detected: n): " + ", ".join(f"{t} -> {d}: {k}" for (t, d), k in worst))


def save_frame(folder: Path, view: JudgedView) -> None:
    """The view's RGB with its instances in view (green) and its detections (red: wrong, blue: right)."""
    folder.mkdir(parents=True, exist_ok=True)
    bgr = cv2.cvtColor(view.rgb, cv2.COLOR_RGB2BGR)
    for inst in view.judgement.instances:
        if inst.area_fraction >= 0.02:
            cv2.rectangle(bgr, inst.box_xyxy_px[:2], (inst.box_xyxy_px[2] - 1, inst.box_xyxy_px[3] - 1), (0, 200, 0), 1)
            cv2.putText(bgr, inst.category, (inst.box_xyxy_px[0] + 2, inst.box_xyxy_px[3] - 4), 0, 0.35, (0, 200, 0))
    for m in view.judgement.detections:
        colour = (255, 0, 0) if m.correct else (0, 0, 255)
        u0, v0, u1, v1 = m.detection.box_xyxy_px
        cv2.rectangle(bgr, (u0, v0), (u1 - 1, v1 - 1), colour, 1)
        cv2.putText(bgr, f"{m.detection.label} {m.detection.score:.2f}", (u0 + 2, v0 + 10), 0, 0.35, colour)
    cv2.imwrite(str(folder / f"w{view.world_seed}-v{view.view_index:03d}-{view.drawn_category.replace(' ', '_')}.png"),
                bgr)


def make_config(args: argparse.Namespace) -> EpisodeConfig:
    direction = None if args.light_dir is None else tuple(float(v) for v in args.light_dir.split(","))
    lighting = RenderLighting(direction, args.ambient, args.diffuse, args.specular, args.shadows)  # type: ignore[arg-type]
    kinect = KinectConfig(width_px=args.width, height_px=args.height, lighting=lighting)
    robot = RobotConfig(sim=SimConfig(renderer=args.renderer), turtlebot=TurtleBot2Config(kinect=kinect))
    return replace(EpisodeConfig(), world=WorldConfig(assets="sh3d"), robot=robot)


def make_detector(args: argparse.Namespace) -> Detector:
    """SSD (the detector episodes run), or a COCO YOLO ONNX export from ``--weights`` (not shipped)."""
    if args.detector == "yolo":
        return YoloOnnxDetector(args.weights, input_size_px=args.yolo_size, score_threshold=args.min_score)
    return CocoSsdDetector(CocoSsdConfig(score_threshold=args.min_score, mask_mode="box"))


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--split", default="test")
    p.add_argument("--offset", type=int, default=0, help="first house of the split")
    p.add_argument("--houses", type=int, default=12)
    p.add_argument("--views", type=int, default=40, help="views drawn per house")
    p.add_argument("--width", type=int, default=320)
    p.add_argument("--height", type=int, default=240)
    p.add_argument("--renderer", default="egl", choices=("tiny", "egl", "auto"),
                   help="egl (default: what episodes with a real detector render with) or tiny")
    p.add_argument("--light-dir", help="x,y,z toward the light (world frame); default PyBullet's")
    p.add_argument("--ambient", type=float, help="TinyRenderer's ambient coefficient (default PyBullet's)")
    p.add_argument("--diffuse", type=float, help="TinyRenderer's diffuse coefficient")
    p.add_argument("--specular", type=float, help="TinyRenderer's specular coefficient")
    p.add_argument("--shadows", action="store_true", help="TinyRenderer's shadow pass")
    p.add_argument("--detector", default="ssd", choices=REAL_DETECTORS,
                   help="ssd (default: the coco extra) or yolo: a COCO YOLO ONNX export given by --weights")
    p.add_argument("--weights", type=Path, help="the YOLO ONNX file (--detector yolo)")
    p.add_argument("--yolo-size", type=int, default=640, help="YOLO's square input, px")
    p.add_argument("--score", type=float, default=0.5, help="the table's score threshold")
    p.add_argument("--min-score", type=float, default=0.2, help="lowest score written to --out")
    p.add_argument("--min-area", type=float, default=0.02)
    p.add_argument("--out", type=Path, default=Path("out/detection/views.jsonl"))
    p.add_argument("--frames", type=Path, help="also save every view's RGB here (PNG)")
    p.add_argument("--from", dest="source", type=Path, help="tabulate a views file instead of rendering")
    args = p.parse_args(argv)
    if args.score < args.min_score:
        p.error(f"--score {args.score} is below --min-score {args.min_score}: the detections under it are not kept")

    if args.source is None and (args.detector == "yolo") != (args.weights is not None):
        p.error("--detector yolo needs --weights FILE.onnx (nothing is downloaded), and only it takes them")
    if args.source is not None:
        records = [json.loads(line) for line in args.source.read_text(encoding="utf-8").splitlines() if line]
        print_table(tabulate((judgement_from_record(r) for r in records), args.score, args.min_area), len(records))
        return 0
    seeds = split_seeds(args.split, args.houses, args.offset)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    frames: list[FrameJudgement] = []
    t0 = time.perf_counter()
    with args.out.open("w", encoding="utf-8") as out:
        for view in judge_views(make_config(args), seeds, args.views, LARGE_COCO_CATEGORIES,
                                lambda: make_detector(args)):
            frames.append(view.judgement)
            if args.frames is not None:
                save_frame(args.frames, view)
            out.write(json.dumps(view_record(view)) + "\n")
    print(f"{args.split} houses {seeds.start}-{seeds.stop - 1}, {args.width}x{args.height} {args.renderer}, "
          f"{args.detector}, {time.perf_counter() - t0:.0f} s; views in {args.out}")
    print_table(tabulate(frames, args.score, args.min_area), len(frames))
    return 0


if __name__ == "__main__":
    sys.exit(main())
