"""``--detector`` and ``--assets``: the perception options that demo, bench and rehearse share."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING, Any

from twin.episode.detector_names import DETECTOR_NAMES

if TYPE_CHECKING:
    from twin.episode.config import EpisodeConfig

ASSETS = ("primitive", "auto", "sh3d")


def add_assets_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--assets", choices=ASSETS, default=None,
                        help="furniture of generated houses: primitive boxes, or real Sweet Home 3D models (sh3d; "
                             "auto uses them where installed). Default: the config's (primitive), sh3d with "
                             "the calibrated or a real detector")


def add_perception_arguments(parser: argparse.ArgumentParser, rehearsal: bool = False) -> None:
    parser.add_argument("--detector", choices=DETECTOR_NAMES, default=None,
                        help="perfect / moderate / calibrated: the ground-truth camera (segmentation) with no error, a "
                             "hand-set one or the one measured of SSD in the twin; ssd: SSD-MobileNet-v2 COCO on the "
                             "rendered pixels (the coco extra); yolo: a COCO YOLO ONNX export from --detector-weights "
                             "(the yolo extra)"
                             + (" (default: the --config file's if it names one, else ssd)" if rehearsal
                                else ""))
    add_weights_argument(parser)
    parser.add_argument("--scene-scorer", choices=("caption", "image"), default=None,
                        help="S(I, o) of the StO map: caption (object-level: a caption of the detections) or image "
                             "(image-level: the frame's ImageNet labels); default the config's (caption)")
    add_assets_argument(parser)


def add_weights_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--detector-weights", type=Path, default=None, metavar="FILE.onnx",
                        help="the local weights of --detector yolo: a COCO YOLO ONNX export with its raw head "
                             "(e.g. YOLO11 format=onnx)")


def chosen_detector(args: argparse.Namespace) -> str | None:
    """--detector, or ``yolo`` when only --detector-weights is given (None: the config's)."""
    return getattr(args, "detector", None) or ("yolo" if getattr(args, "detector_weights", None) else None)


def weights_change(args: argparse.Namespace) -> dict[str, str]:
    """``perception.yolo_weights`` from --detector-weights; the file is checked, and the path made absolute,
    by :func:`twin.config_files.episode_config`."""
    from finder.errors import ConfigError

    weights: Path | None = getattr(args, "detector_weights", None)
    if weights is None:
        return {}
    if chosen_detector(args) != "yolo":
        raise ConfigError(f"--detector-weights gives the weights of --detector yolo, not of {args.detector!r}")
    return {"perception.yolo_weights": str(weights)}


def perception_changes(args: argparse.Namespace) -> dict[str, Any]:
    """The config changes the options ask for, with what the detector brings
    (:func:`twin.episode.config.perception_settings`: real furniture and EGL for a real detector) unless
    --assets says otherwise."""
    from twin.episode.config import perception_settings

    changes: dict[str, Any] = {}
    detector = chosen_detector(args)
    if detector is not None:
        changes["perception.detector"] = detector
        changes.update(perception_settings(detector))
    changes.update(weights_change(args))
    if getattr(args, "scene_scorer", None) is not None:
        changes["perception.scene_scorer"] = args.scene_scorer
    if args.assets is not None:
        changes["world.assets"] = args.assets
    return changes


def twin_episode_config(args: argparse.Namespace, changes: dict[str, Any] | None = None,
                        default_detector: str | None = None) -> EpisodeConfig:
    """The episode configuration of a command that runs the twin (demo, bench, rehearse): ``--config`` with
    the command's ``changes`` and its perception options, checked and its networks loaded before any
    episode (:func:`twin.episode.perception.prepare_perception`)."""
    from twin.config_files import episode_config
    from twin.episode.perception import prepare_perception

    config = episode_config(args.config, {**(changes or {}), **perception_changes(args)}, default_detector)
    prepare_perception(config)
    return config
