"""``McapRecorder``: one episode as an MCAP file that Foxglove opens directly (``McapSink``: the file).

Channels (protobuf, Foxglove schemas, stamped with simulated time in ns as log/publish time):

==============================  ===========================  ==========================================
topic                           schema                       content
==============================  ===========================  ==========================================
/camera/rgb/compressed          foxglove.CompressedImage     JPEG of the RGB image
/camera/depth                   foxglove.RawImage            16UC1 millimetres (0 = invalid) or 32FC1 m
/camera/calibration             foxglove.CameraCalibration   K, R = I, P = [K | 0], no distortion
/detections                     foxglove.ImageAnnotations    boxes and "label score" in image pixels
/tf                             foxglove.FrameTransforms     map->odom, odom->base_footprint,
                                                             base_footprint->camera_rgb_optical_frame,
                                                             map->ground_truth/base_footprint
/map/occupancy                  foxglove.Grid                int8 field ``occupancy`` (-1, 0..100)
/map/unified                    foxglove.Grid                float32 field ``value``
/map/score/<target>             foxglove.Grid                float32 field ``value`` (StO of a target)
/map/semantic                   foxglove.Grid                ``label`` int16, ``evidence``, RGBA
/map/semantic/labels            JSON                         label index -> name and colour
/plan/path                      foxglove.SceneUpdate         line strip
/frontiers                      foxglove.SceneUpdate         spheres + value texts
/metrics                        JSON                         the episode metrics
==============================  ===========================  ==========================================

The method's maps, path and frontiers live in the frame its poses are expressed in: the odometry
frame (``RgbdFrame.T_world_camera`` is odometry composed with the mount). ``map -> odom`` is the
identity unless a correction is given, so a drifting robot shows as ``base_footprint`` parting
from ``ground_truth/base_footprint``.

The file is written in compressed chunks; ``close()`` (also run by ``__exit__``, so an exception
mid-episode still ends in a readable file) writes the summary and footer. Nothing is written after
it: further calls raise ``RecordingClosedError``. ``record_step`` flushes the completed chunks to
disk, so even a killed process leaves a prefix that ``mcap_reader.recover_recording`` turns into a
finished file.

The channel logic is :class:`twin.recording.recorder.Recorder`'s, over any sink; the same channels
are served live by :class:`twin.recording.live.LiveRecorder`.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any, BinaryIO

from google.protobuf.message import Message
from mcap.writer import CompressionType, Writer
from mcap_protobuf.schema import register_schema

from finder.geometry import FloatArray
from twin.recording.json_channel import OBJECT_SCHEMA, encode_json
from twin.recording.recorder import Recorder
from twin.recording.recorder_config import Frames, RecorderConfig, Topics, topic_safe
from twin.recording.sinks import RecordingClosedError

__all__ = ["Frames", "McapRecorder", "McapSink", "RecorderConfig", "RecordingClosedError", "Topics", "topic_safe"]

_COMPRESSION = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4, "none": CompressionType.NONE}


class McapSink:
    """An MCAP file as a :class:`~twin.recording.sinks.MessageSink`: it takes every message."""

    def __init__(
        self, path: str | Path, config: RecorderConfig | None = None, metadata: Mapping[str, str] | None = None
    ) -> None:
        self.path = Path(path)
        config = config or RecorderConfig()
        self._file: BinaryIO = self.path.open("wb")
        self._closed = False
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self._counts: dict[str, int] = {}
        try:
            self._writer = Writer(
                self._file, chunk_size=config.chunk_size_bytes, compression=_COMPRESSION[config.compression]
            )
            self._writer.start(profile="", library="finder-twin McapRecorder")
            if metadata:
                self._writer.add_metadata("episode", {str(k): str(v) for k, v in metadata.items()})
        except BaseException:
            self._file.close()
            raise

    @property
    def closed(self) -> bool:
        return self._closed

    @property
    def message_counts(self) -> dict[str, int]:
        """Messages written so far, per topic (a copy)."""
        return dict(self._counts)

    def close(self) -> None:
        """Write the summary and footer and close the file; safe to call more than once."""
        if self._closed:
            return
        self._closed = True
        try:
            self._writer.finish()
        finally:
            self._file.close()

    def _check_open(self) -> None:
        if self._closed:
            raise RecordingClosedError(f"recording {self.path} is closed")

    def _channel(self, topic: str, schema_name: str, encoding: str, make_schema: Any) -> int:
        known = self._channels.get(topic)
        if known is not None:
            return known
        schema_id = self._schemas.get(schema_name)
        if schema_id is None:
            schema_id = make_schema()
            self._schemas[schema_name] = schema_id
        channel_id = self._writer.register_channel(topic=topic, message_encoding=encoding, schema_id=schema_id)
        self._channels[topic] = channel_id
        return channel_id

    def _add(self, topic: str, channel_id: int, t_ns: int, data: bytes) -> None:
        seq = self._counts.get(topic, 0)
        self._writer.add_message(channel_id=channel_id, log_time=t_ns, data=data, publish_time=t_ns, sequence=seq)
        self._counts[topic] = seq + 1

    def wants_protobuf(self, topic: str, message_type: type[Message]) -> bool:
        self._check_open()
        return True

    def wants_json(self, topic: str, schema_name: str) -> bool:
        self._check_open()
        return True

    def write_protobuf(self, topic: str, t_ns: int, message: Message) -> None:
        """Any protobuf message on ``topic`` (one schema per topic, registered on first use)."""
        self._check_open()
        cls = type(message)
        name = cls.DESCRIPTOR.full_name
        channel_id = self._channel(topic, name, "protobuf", lambda: register_schema(self._writer, cls))
        self._add(topic, channel_id, t_ns, message.SerializeToString())

    def write_json(self, topic: str, t_ns: int, value: Any, schema_name: str = "finder.Json") -> None:
        """A JSON object (dataclasses, numpy values and NaN are converted, see ``to_jsonable``)."""
        self._check_open()

        def make_schema() -> int:
            return int(self._writer.register_schema(name=schema_name, encoding="jsonschema", data=OBJECT_SCHEMA))

        channel_id = self._channel(topic, schema_name, "json", make_schema)
        self._add(topic, channel_id, t_ns, encode_json(value))

    def flush(self) -> None:
        """Push completed chunks to disk (the open chunk stays in memory until it fills or ``close``)."""
        self._check_open()
        self._file.flush()


class McapRecorder(Recorder):
    """Writes one episode to ``path``; call ``record_step`` once per decision step and ``record_metrics`` at the end."""

    def __init__(
        self,
        path: str | Path,
        config: RecorderConfig | None = None,
        T_footprint_optical: FloatArray | None = None,
        metadata: Mapping[str, str] | None = None,
    ) -> None:
        config = config or RecorderConfig()
        self.file = McapSink(path, config, metadata)
        super().__init__(self.file, config, T_footprint_optical)
        self.path = self.file.path

    def __enter__(self) -> McapRecorder:
        return self

    @property
    def message_counts(self) -> dict[str, int]:
        """Messages written so far, per topic (a copy)."""
        return self.file.message_counts

    def _describe(self) -> str:
        return str(self.path)
