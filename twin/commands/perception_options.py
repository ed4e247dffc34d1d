"""``--detector`` and ``--assets``: the perception options that demo, bench and rehearse share."""

from __future__ import annotations

import argparse
from typing import Any

DETECTORS = ("perfect", "moderate", "calibrated", "ssd")
REAL_DETECTORS = ("ssd",)  # read the rendered pixels: they need real furniture
CALIBRATED = ("calibrated",)  # fitted on real furniture: its houses should have it too
ASSETS = ("primitive", "auto", "sh3d")


def add_assets_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--assets", choices=ASSETS, default=None,
                        help="furniture of generated houses: primitive boxes, or real Sweet Home 3D models (sh3d; "
                             "auto uses them where installed). Default: the config's (primitive), sh3d with "
                             "a real detector")  # fmt: skip


def add_perception_arguments(parser: argparse.ArgumentParser, default: str | None = None) -> None:
    parser.add_argument("--detector", choices=DETECTORS, default=default,
                        help="perfect / moderate / calibrated: the ground-truth camera (segmentation) with no error, a "
                             "hand-set one or the one measured of SSD in the twin; ssd: SSD-MobileNet-v2 COCO on the "
                             "rendered pixels (the coco extra)"
                             + ("" if default is None else f" (default {default})"))  # fmt: skip
    parser.add_argument("--scene-scorer", choices=("caption", "image"), default=None,
                        help="S(I, o) of the StO map: caption (object-level: a caption of the detections) or image "
                             "(image-level: the frame's ImageNet labels); default the config's (caption)")  # fmt: skip
    add_assets_argument(parser)


def perception_changes(args: argparse.Namespace) -> dict[str, Any]:
    """The config changes the options ask for. A real detector brings real furniture (unless --assets says)
    and the EGL renderer where it loads: on EGL's frames SSD finds twice what it finds on TinyRenderer's
    (benchmarks/bench_detection.py: 25.7% against 13.2% of the large objects in view)."""
    changes: dict[str, Any] = {}
    detector = getattr(args, "detector", None)
    if detector is not None:
        changes["perception.detector"] = detector
    if getattr(args, "scene_scorer", None) is not None:
        changes["perception.scene_scorer"] = args.scene_scorer
    if args.assets is not None:
        changes["world.assets"] = args.assets
    elif detector in REAL_DETECTORS + CALIBRATED:
        changes["world.assets"] = "sh3d"
    if detector in REAL_DETECTORS:
        changes["robot.sim.renderer"] = "auto"
    return changes
