"""What a recording holds and how it is named: topics, frames and the recorder's options.

Shared by every sink (the MCAP file, the Foxglove live server): the same config gives the same
channels wherever they go. ``compression`` and ``chunk_size_bytes`` matter to the MCAP file only.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Literal

from finder.errors import ConfigError
from twin.recording import foxglove_messages as fm

COMPRESSIONS: tuple[str, ...] = ("zstd", "lz4", "none")


@dataclass(frozen=True)
class Topics:
    rgb: str = "/camera/rgb/compressed"
    depth: str = "/camera/depth"
    calibration: str = "/camera/calibration"
    detections: str = "/detections"
    tf: str = "/tf"
    occupancy: str = "/map/occupancy"
    unified: str = "/map/unified"
    score_prefix: str = "/map/score/"
    semantic: str = "/map/semantic"
    semantic_labels: str = "/map/semantic/labels"
    path: str = "/plan/path"
    frontiers: str = "/frontiers"
    metrics: str = "/metrics"

    def score(self, target: str) -> str:
        return self.score_prefix + topic_safe(target)


@dataclass(frozen=True)
class Frames:
    map: str = "map"
    odom: str = "odom"
    base: str = "base_footprint"
    camera: str = "camera_rgb_optical_frame"
    ground_truth: str = "ground_truth/base_footprint"


@dataclass(frozen=True)
class RecorderConfig:
    depth_encoding: Literal["16UC1", "32FC1"] = "16UC1"
    jpeg_quality: int = 90
    compression: Literal["zstd", "lz4", "none"] = "zstd"
    chunk_size_bytes: int = 1 << 20
    maps_every_n_steps: int = 1  # record_step writes the grids on every n-th call
    crop_maps_to_explored: bool = True  # FinderMaps grids cover only the explored window
    semantic_min_evidence: float = 0.1
    topics: Topics = field(default_factory=Topics)
    frames: Frames = field(default_factory=Frames)

    def __post_init__(self) -> None:
        if self.depth_encoding not in fm.DEPTH_ENCODINGS:
            raise ConfigError(f"RecorderConfig.depth_encoding must be one of {fm.DEPTH_ENCODINGS}")
        if not 1 <= self.jpeg_quality <= 100:
            raise ConfigError("RecorderConfig.jpeg_quality must be in [1, 100]")
        if self.compression not in COMPRESSIONS:
            raise ConfigError(f"RecorderConfig.compression must be one of {COMPRESSIONS}")
        if self.chunk_size_bytes < 1024 or self.maps_every_n_steps < 1:
            raise ConfigError("RecorderConfig: chunk_size_bytes >= 1024 and maps_every_n_steps >= 1")


def topic_safe(name: str) -> str:
    """A target name as a topic segment: runs of anything but [A-Za-z0-9_] become one '_'."""
    return re.sub(r"[^A-Za-z0-9_]+", "_", name.strip()).strip("_") or "unnamed"
