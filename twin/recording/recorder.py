"""``Recorder``: an episode's channels (camera, tf, detections, maps, plan, metrics) over any sink.

The channel table is in :mod:`twin.recording.mcap_writer`; :class:`~twin.recording.mcap_writer.McapRecorder`
is this over an MCAP file, :class:`~twin.recording.live.LiveRecorder` over a Foxglove live server,
and a :class:`~twin.recording.sinks.TeeSink` gives both at once. Every message is stamped with
simulated time in ns; a message nobody takes (a live channel without a subscriber) is not built.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from types import TracebackType
from typing import Any

import numpy as np
from foxglove_schemas_protobuf.CameraCalibration_pb2 import CameraCalibration
from foxglove_schemas_protobuf.CompressedImage_pb2 import CompressedImage
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.Grid_pb2 import Grid
from foxglove_schemas_protobuf.ImageAnnotations_pb2 import ImageAnnotations
from foxglove_schemas_protobuf.RawImage_pb2 import RawImage
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from google.protobuf.message import Message
from numpy.typing import ArrayLike, NDArray

from finder.geometry import FloatArray, invert_transform
from finder.mapping.frontiers import Frontier
from finder.mapping.grid import GridSpec, OccupancyGrid
from finder.mapping.maps import FinderMaps
from finder.types import CameraIntrinsics, Detection, Pose2D, RgbdFrame
from twin.recording import foxglove_messages as fm
from twin.recording.markers import detection_annotations, frontier_update, path_update
from twin.recording.recorder_config import RecorderConfig
from twin.recording.sinks import MessageSink, RecordingClosedError


class Recorder:
    """Writes one episode to ``sink``; call ``record_step`` once per decision step and ``record_metrics`` at the end."""

    def __init__(
        self, sink: MessageSink, config: RecorderConfig | None = None, T_footprint_optical: FloatArray | None = None
    ) -> None:
        self.sink = sink
        self.config = config or RecorderConfig()
        self._T_footprint_optical = None if T_footprint_optical is None else np.array(T_footprint_optical)
        self._closed = False
        self._steps = 0
        self._last_ns = 0

    @property
    def has_camera_mount(self) -> bool:
        return self._T_footprint_optical is not None

    def set_camera_mount(self, T_footprint_optical: FloatArray) -> None:
        """The Kinect's mount (``base_footprint`` -> optical frame), once the robot is known. Without it a step
        recovers the mount from the frame and the odometry pose it is given, which is right only when that
        pose is the one the frame was taken at."""
        self._T_footprint_optical = np.array(T_footprint_optical, dtype=np.float64)

    # -- lifecycle ------------------------------------------------------------------------------
    def __enter__(self) -> Recorder:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()

    @property
    def closed(self) -> bool:
        return self._closed

    def close(self) -> None:
        """Close the sink; safe to call more than once. Nothing is written after it."""
        if self._closed:
            return
        self._closed = True
        self.sink.close()

    def _describe(self) -> str:
        return type(self.sink).__name__

    def _check_open(self) -> None:
        if self._closed:
            raise RecordingClosedError(f"recording {self._describe()} is closed")

    # -- low-level writes -----------------------------------------------------------------------
    def _wants(self, topic: str, message_type: type[Message], t_ns: int) -> bool:
        """Check the recorder is open, note the time, declare the channel: is a message on it wanted?"""
        self._check_open()
        self._last_ns = max(self._last_ns, t_ns)
        return self.sink.wants_protobuf(topic, message_type)

    def write_protobuf(self, topic: str, t_ns: int, message: Message) -> None:
        """Any protobuf message on ``topic`` (one schema per topic, registered on first use)."""
        self._check_open()
        self._last_ns = max(self._last_ns, t_ns)
        self.sink.write_protobuf(topic, t_ns, message)

    def write_json(self, topic: str, t_ns: int, value: Any, schema_name: str = "finder.Json") -> None:
        """A JSON object (dataclasses, numpy values and NaN are converted, see ``to_jsonable``)."""
        self._check_open()
        self._last_ns = max(self._last_ns, t_ns)
        self.sink.write_json(topic, t_ns, value, schema_name)

    def flush(self) -> None:
        """Push what the sink buffers (an MCAP file: its completed chunks) out."""
        self._check_open()
        self.sink.flush()

    # -- camera ---------------------------------------------------------------------------------
    def record_frame(self, frame: RgbdFrame) -> None:
        """RGB (JPEG), depth and calibration of one frame, all stamped ``frame.stamp_s``."""
        t = fm.stamp_ns(frame.stamp_s)
        if self._wants(self.config.topics.rgb, CompressedImage, t):
            msg = fm.compressed_rgb(t, self.config.frames.camera, frame.rgb, self.config.jpeg_quality)
            self.sink.write_protobuf(self.config.topics.rgb, t, msg)
        self.record_depth(frame.stamp_s, frame.depth_m)
        self.record_calibration(frame.stamp_s, frame.intrinsics)

    def record_depth(self, stamp_s: float, depth_m: NDArray[np.float32]) -> None:
        t = fm.stamp_ns(stamp_s)
        if self._wants(self.config.topics.depth, RawImage, t):
            msg = fm.raw_depth(t, self.config.frames.camera, depth_m, self.config.depth_encoding)
            self.sink.write_protobuf(self.config.topics.depth, t, msg)

    def record_calibration(self, stamp_s: float, intrinsics: CameraIntrinsics) -> None:
        t = fm.stamp_ns(stamp_s)
        if self._wants(self.config.topics.calibration, CameraCalibration, t):
            msg = fm.calibration(t, self.config.frames.camera, intrinsics)
            self.sink.write_protobuf(self.config.topics.calibration, t, msg)

    def record_detections(self, stamp_s: float, detections: Sequence[Detection]) -> None:
        """Use the image's stamp so Foxglove's image panel pairs the boxes with that image."""
        t = fm.stamp_ns(stamp_s)
        if self._wants(self.config.topics.detections, ImageAnnotations, t):
            self.sink.write_protobuf(self.config.topics.detections, t, detection_annotations(t, detections))

    # -- transforms -----------------------------------------------------------------------------
    def record_tf(
        self,
        stamp_s: float,
        odom_pose: Pose2D,
        T_footprint_optical: FloatArray | None = None,
        map_to_odom: Pose2D | None = None,
        ground_truth_pose: Pose2D | None = None,
    ) -> None:
        """The tf tree of one instant; the mount falls back to the one given to the constructor."""
        t = fm.stamp_ns(stamp_s)
        if not self._wants(self.config.topics.tf, FrameTransforms, t):
            return
        fr = self.config.frames
        mount = T_footprint_optical if T_footprint_optical is not None else self._T_footprint_optical
        transforms = [
            fm.frame_transform(t, fr.map, fr.odom, (map_to_odom or Pose2D(0.0, 0.0, 0.0)).as_matrix()),
            fm.frame_transform(t, fr.odom, fr.base, odom_pose.as_matrix()),
        ]
        if mount is not None:
            transforms.append(fm.frame_transform(t, fr.base, fr.camera, mount))
        if ground_truth_pose is not None:
            transforms.append(fm.frame_transform(t, fr.map, fr.ground_truth, ground_truth_pose.as_matrix()))
        self.sink.write_protobuf(self.config.topics.tf, t, FrameTransforms(transforms=transforms))

    # -- maps -----------------------------------------------------------------------------------
    def record_occupancy(self, stamp_s: float, occupancy: OccupancyGrid) -> None:
        t = fm.stamp_ns(stamp_s)
        if self._wants(self.config.topics.occupancy, Grid, t):
            msg = fm.occupancy_grid(t, self.config.frames.odom, occupancy)
            self.sink.write_protobuf(self.config.topics.occupancy, t, msg)

    def record_value_map(self, topic: str, stamp_s: float, spec: GridSpec, values: NDArray[np.floating]) -> None:
        """A float32 grid (field ``value``) on any topic, in the odometry frame."""
        t = fm.stamp_ns(stamp_s)
        if self._wants(topic, Grid, t):
            self.sink.write_protobuf(topic, t, fm.value_grid(t, self.config.frames.odom, spec, values))

    def record_unified(self, stamp_s: float, spec: GridSpec, unified: NDArray[np.floating]) -> None:
        self.record_value_map(self.config.topics.unified, stamp_s, spec, unified)

    def record_scores(
        self, stamp_s: float, spec: GridSpec, targets: Sequence[str], values: NDArray[np.floating]
    ) -> None:
        """Per-target StO values (K x H x W), one topic per target."""
        if len(targets) != values.shape[0]:
            raise ValueError(f"{len(targets)} targets but {values.shape[0]} score channels")
        for k, target in enumerate(targets):
            self.record_value_map(self.config.topics.score(target), stamp_s, spec, values[k])

    def record_semantic(
        self, stamp_s: float, spec: GridSpec, evidence: NDArray[np.float32], labels: Sequence[str]
    ) -> None:
        """Argmax semantic label grid plus its legend (label index -> name, RGB) as JSON."""
        if len(labels) != evidence.shape[0]:
            raise ValueError(f"{len(labels)} labels but {evidence.shape[0]} evidence channels")
        t = fm.stamp_ns(stamp_s)
        topics = self.config.topics
        if self._wants(topics.semantic, Grid, t):
            msg = fm.semantic_grid(t, self.config.frames.odom, spec, evidence, self.config.semantic_min_evidence)
            self.sink.write_protobuf(topics.semantic, t, msg)
        if self.sink.wants_json(topics.semantic_labels, "finder.SemanticLegend"):
            palette = fm.label_palette(len(labels))
            legend = {"labels": [{"index": i, "name": n, "rgb": palette[i]} for i, n in enumerate(labels)]}
            self.sink.write_json(topics.semantic_labels, t, legend, "finder.SemanticLegend")

    def record_maps(self, stamp_s: float, maps: FinderMaps) -> None:
        """Occupancy, unified, every target's StO and the semantic map of a ``FinderMaps``."""
        spec, topics, t = maps.spec, self.config.topics, fm.stamp_ns(stamp_s)
        rows, cols = slice(0, spec.height_cells), slice(0, spec.width_cells)
        window = maps.occupancy.explored_window() if self.config.crop_maps_to_explored else None
        if window is not None and window.rows > 0 and window.cols > 0:
            spec = spec.subgrid(window.row0, window.col0, window.rows, window.cols)
            rows = slice(window.row0, window.row0 + window.rows)
            cols = slice(window.col0, window.col0 + window.cols)
        if self._wants(topics.occupancy, Grid, t):
            occupancy = maps.occupancy_grid()
            self.record_occupancy(stamp_s, OccupancyGrid(spec, np.ascontiguousarray(occupancy.data[rows, cols])))
        if self._wants(topics.unified, Grid, t):
            self.record_unified(stamp_s, spec, maps.unified()[rows, cols])
        if maps.targets:
            self.record_scores(stamp_s, spec, maps.targets, maps.scene.values[:, rows, cols])
        labels = maps.semantic.labels
        self.record_semantic(stamp_s, spec, maps.semantic.evidence[: len(labels), rows, cols], labels)

    # -- plan -----------------------------------------------------------------------------------
    def record_path(self, stamp_s: float, path_xy_m: ArrayLike) -> None:
        t = fm.stamp_ns(stamp_s)
        if self._wants(self.config.topics.path, SceneUpdate, t):
            self.sink.write_protobuf(self.config.topics.path, t, path_update(t, self.config.frames.odom, path_xy_m))

    def record_frontiers(self, stamp_s: float, frontiers: Sequence[Frontier], chosen: int | None = None) -> None:
        t = fm.stamp_ns(stamp_s)
        if self._wants(self.config.topics.frontiers, SceneUpdate, t):
            msg = frontier_update(t, self.config.frames.odom, frontiers, chosen)
            self.sink.write_protobuf(self.config.topics.frontiers, t, msg)

    def record_metrics(self, metrics: Mapping[str, Any] | Any, stamp_s: float | None = None) -> None:
        """The episode metrics (a mapping or a dataclass such as ``EpisodeRow``); default stamp: the last one."""
        t = self._last_ns if stamp_s is None else fm.stamp_ns(stamp_s)
        self.write_json(self.config.topics.metrics, t, metrics, "finder.EpisodeRow")

    # -- one decision step ----------------------------------------------------------------------
    def record_step(
        self,
        stamp_s: float,
        frame: RgbdFrame,
        odom_pose: Pose2D,
        detections: Sequence[Detection] = (),
        maps: FinderMaps | None = None,
        occupancy: OccupancyGrid | None = None,
        frontiers: Sequence[Frontier] | None = None,
        path_xy_m: ArrayLike | None = None,
        ground_truth_pose: Pose2D | None = None,
        chosen_frontier: int | None = None,
    ) -> None:
        """Everything of one decision step; grids only every ``maps_every_n_steps``-th call.

        Without a mount given to the constructor, ``base_footprint -> camera`` is recovered from
        the frame: ``T_footprint_optical = inv(T_odom_footprint) @ frame.T_world_camera``.
        ``occupancy`` is recorded when given and no ``maps`` are (``maps`` carry their own).
        """
        self._check_open()
        mount = self._T_footprint_optical
        if mount is None:
            mount = invert_transform(odom_pose.as_matrix()) @ np.asarray(frame.T_world_camera, dtype=np.float64)
        self.record_tf(stamp_s, odom_pose, mount, ground_truth_pose=ground_truth_pose)
        self.record_frame(frame)
        self.record_detections(frame.stamp_s, detections)
        if self._steps % self.config.maps_every_n_steps == 0:
            if maps is not None:
                self.record_maps(stamp_s, maps)
            elif occupancy is not None:
                self.record_occupancy(stamp_s, occupancy)
        if frontiers is not None:
            self.record_frontiers(stamp_s, frontiers, chosen_frontier)
        if path_xy_m is not None:
            self.record_path(stamp_s, path_xy_m)
        self._steps += 1
        self.sink.flush()
