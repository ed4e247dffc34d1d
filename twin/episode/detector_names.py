"""The detectors an episode perceives with, by name (``PerceptionConfig.detector`` and the commands'
``--detector``): the ground-truth camera's, which label the simulator's segmentation, and the real
networks, which read the rendered pixels (:mod:`twin.episode.perception` builds them). Imports nothing
else: the command line's parser takes its choices from here."""

from __future__ import annotations

from typing import Literal, get_args

GroundTruthDetectorName = Literal["perfect", "moderate", "calibrated"]
RealDetectorName = Literal["ssd", "yolo"]
DetectorName = Literal[GroundTruthDetectorName, RealDetectorName]

GROUND_TRUTH_DETECTORS: tuple[str, ...] = get_args(GroundTruthDetectorName)
REAL_DETECTORS: tuple[str, ...] = get_args(RealDetectorName)
DETECTOR_NAMES: tuple[str, ...] = get_args(DetectorName)
