"""``--detector`` and ``--assets``: the perception options that demo, bench and rehearse share."""

from __future__ import annotations

import argparse
from typing import Any

DETECTORS = ("perfect", "moderate", "ssd")
REAL_DETECTORS = ("ssd",)  # read the rendered pixels: they need real furniture
ASSETS = ("primitive", "auto", "sh3d")


def add_assets_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--assets", choices=ASSETS, default=None,
                        help="furniture of generated houses: primitive boxes, or real Sweet Home 3D models (sh3d; "
                             "auto uses them where installed). Default: the config's (primitive), sh3d with "
                             "a real detector")  # fmt: skip


def add_perception_arguments(parser: argparse.ArgumentParser, default: str | None = None) -> None:
    parser.add_argument("--detector", choices=DETECTORS, default=default,
                        help="perfect / moderate: the ground-truth camera (segmentation) with no or a hand-set error "
                             "model; ssd: SSD-MobileNet-v2 COCO on the rendered pixels (the coco extra)"
                             + ("" if default is None else f" (default {default})"))  # fmt: skip
    add_assets_argument(parser)


def perception_changes(args: argparse.Namespace) -> dict[str, Any]:
    """The config changes the options ask for; a real detector brings real furniture unless --assets says."""
    changes: dict[str, Any] = {}
    detector = getattr(args, "detector", None)
    if detector is not None:
        changes["perception.detector"] = detector
    if args.assets is not None:
        changes["world.assets"] = args.assets
    elif detector in REAL_DETECTORS:
        changes["world.assets"] = "sh3d"
    return changes
