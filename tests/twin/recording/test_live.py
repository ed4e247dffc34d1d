"""Foxglove live: the recording's channels over the SDK's WebSocket server, read by a raw client on loopback.

The client speaks the protocol by hand: JSON ``serverInfo``/``advertise`` from the server, a JSON
``subscribe`` from the client, then binary messageData frames (opcode 1, u32 subscription id,
u64 log time in ns, the payload). Every wait is bounded in time and in message count.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import socket
import struct
import time
from collections.abc import Iterator
from contextlib import ExitStack
from pathlib import Path
from typing import Any

import numpy as np
import pytest

pytest.importorskip("foxglove")
pytest.importorskip("websockets")
pytest.importorskip("mcap")

from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.Grid_pb2 import Grid
from websockets.exceptions import InvalidStatus
from websockets.sync.client import ClientConnection, connect
from websockets.typing import Subprotocol

from finder.errors import ConfigError
from finder.mapping.grid import GridSpec
from finder.mapping.maps import FinderMaps
from finder.perception.text_embedders import HashingEmbedder
from finder.types import Detection, Pose2D, RgbdFrame
from tests.finder.mapping.scenes import KINECT_160, Box, camera_pose, observe, room_with_corridor
from twin.recording.live import LiveRecorder, LiveServerError
from twin.recording.mcap_reader import channel_summaries
from twin.recording.mcap_writer import McapRecorder, McapSink
from twin.recording.recorder import Recorder
from twin.recording.sinks import RecordingClosedError, TeeSink

SUBPROTOCOL = Subprotocol("foxglove.sdk.v1")  # the one the SDK server accepts ("foxglove.websocket.v1" gets HTTP 400)
SPEC = GridSpec.centered(12.0, 12.0)
TARGETS = ("tv", "potted plant")
CAMERA_HEIGHT_M = 0.3
STEPS = 3
TIMEOUT_S = 5.0
MAX_FRAMES = 200


def _step(k: int) -> tuple[float, RgbdFrame, list[Detection], Pose2D]:
    yaw = k * math.pi / 3
    boxes = [*room_with_corridor(), Box(1.0, 1.6, -0.3, 0.3, 0.0, 0.5, "couch")]
    frame, dets = observe(boxes, camera_pose(0.1 * k, 0.0, yaw, CAMERA_HEIGHT_M), KINECT_160)
    stamp = 0.5 * k
    return stamp, dataclasses.replace(frame, stamp_s=stamp), dets, Pose2D(0.1 * k, 0.0, yaw)


def _record(rec: Recorder, maps: FinderMaps, steps: range) -> None:
    for k in steps:
        stamp, frame, dets, odom = _step(k)
        maps.update(frame, dets, {"tv": 0.2 * k, "potted plant": 0.1})
        frontiers = maps.frontiers(odom)
        path_xy = [[0.0, 0.0], [0.5, 0.2 * k], [1.0, 0.0]]
        rec.record_step(stamp, frame, odom, dets, maps, None, frontiers, path_xy, Pose2D(0.01 * k, 0.0, odom.yaw_rad))


def _connect(port: int) -> ClientConnection:
    return connect(f"ws://127.0.0.1:{port}", subprotocols=[SUBPROTOCOL], proxy=None, open_timeout=TIMEOUT_S,
                   max_size=1 << 24)


def _frames(ws: ClientConnection) -> Iterator[str | bytes]:
    """What the server sends, until it has been quiet for ``TIMEOUT_S`` or ``MAX_FRAMES`` came."""
    for _ in range(MAX_FRAMES):
        try:
            yield ws.recv(timeout=TIMEOUT_S)
        except TimeoutError:
            return


def _advertised(ws: ClientConnection, topics: set[str]) -> dict[str, dict[str, Any]]:
    """Topic -> advertised channel, read until every topic in ``topics`` was advertised."""
    channels: dict[str, dict[str, Any]] = {}
    for frame in _frames(ws):
        message = json.loads(frame)
        if message["op"] == "advertise":
            channels.update({c["topic"]: c for c in message["channels"]})
        if topics <= set(channels):
            break
    return channels


def _wait_subscribed(rec: LiveRecorder, topic: str, message_type: type) -> None:
    deadline = time.monotonic() + TIMEOUT_S
    while not rec.server.wants_protobuf(topic, message_type):
        assert time.monotonic() < deadline, f"the server never saw the subscription to {topic}"
        time.sleep(0.01)


def _refused_soon(port: int) -> bool:
    """Whether connections to ``port`` are refused within ``TIMEOUT_S`` (the SDK closes the listening
    socket moments after ``stop()`` returns: a connection in between is accepted and dropped)."""
    deadline = time.monotonic() + TIMEOUT_S
    while time.monotonic() < deadline:
        try:
            socket.create_connection(("127.0.0.1", port), timeout=TIMEOUT_S).close()
        except ConnectionRefusedError:
            return True
        time.sleep(0.02)
    return False


def _mcap_channels(path: Path) -> dict[str, tuple[str, str]]:
    maps = FinderMaps(SPEC, HashingEmbedder(), TARGETS)
    with McapRecorder(path) as rec:
        _record(rec, maps, range(STEPS))
        rec.record_metrics({"success": True})
    return {t: (c.schema_name, c.message_encoding) for t, c in channel_summaries(path).items()}


def test_a_client_gets_the_recordings_channels_and_decodes_what_it_subscribed(tmp_path: Path) -> None:
    expected = _mcap_channels(tmp_path / "same.mcap")
    maps = FinderMaps(SPEC, HashingEmbedder(), TARGETS)
    with LiveRecorder(port=0) as rec:
        assert rec.port > 0 and rec.url == f"ws://127.0.0.1:{rec.port}"
        _record(rec, maps, range(1))  # nobody is connected yet: this only declares the channels
        with _connect(rec.port) as ws:
            assert ws.subprotocol == SUBPROTOCOL
            info = json.loads(ws.recv(timeout=TIMEOUT_S))
            assert info["op"] == "serverInfo" and info["name"] == "finder-twin"
            channels = _advertised(ws, set(expected) - {"/metrics"})
            subscribed = {"/tf": 1, "/map/occupancy": 2}
            ws.send(json.dumps({"op": "subscribe", "subscriptions": [
                {"id": sub, "channelId": channels[topic]["id"]} for topic, sub in subscribed.items()]}))
            _wait_subscribed(rec, "/tf", FrameTransforms)
            _wait_subscribed(rec, "/map/occupancy", Grid)
            _record(rec, maps, range(1, STEPS))
            rec.record_metrics({"success": True})
            received: dict[int, list[tuple[int, bytes]]] = {1: [], 2: []}
            for frame in _frames(ws):
                if isinstance(frame, str):
                    message = json.loads(frame)
                    if message["op"] == "advertise":
                        channels.update({c["topic"]: c for c in message["channels"]})
                else:
                    opcode, sub, log_time_ns = struct.unpack_from("<BIQ", frame)
                    assert opcode == 1 and sub in received, "only the subscribed channels are sent"
                    received[sub].append((log_time_ns, frame[13:]))
                if len(received[1]) == len(received[2]) == STEPS - 1 and "/metrics" in channels:
                    break
    advertised = {t: (c["schemaName"], c["encoding"]) for t, c in channels.items()}
    assert advertised == expected  # the same topics, schema names and encodings as the MCAP file
    assert channels["/tf"]["schemaEncoding"] == "protobuf"
    assert channels["/metrics"]["schemaEncoding"] == "jsonschema"

    assert [t for t, _ in received[1]] == [round(0.5 * k * 1e9) for k in range(1, STEPS)]  # simulated time
    tf = FrameTransforms.FromString(received[1][-1][1])
    edges = {(t.parent_frame_id, t.child_frame_id): t for t in tf.transforms}
    odom = edges[("odom", "base_footprint")]
    assert math.isclose(odom.translation.x, 0.1 * (STEPS - 1), abs_tol=1e-9)
    assert math.isclose(odom.rotation.z, math.sin((STEPS - 1) * math.pi / 6), abs_tol=1e-9)
    mount = edges[("base_footprint", "camera_rgb_optical_frame")]
    assert math.isclose(mount.translation.z, CAMERA_HEIGHT_M, abs_tol=1e-9)

    grid = Grid.FromString(received[2][-1][1])
    window = maps.occupancy.explored_window()
    assert window is not None
    assert grid.frame_id == "odom" and (grid.column_count, len(grid.data)) == (window.cols, window.rows * window.cols)
    assert math.isclose(grid.cell_size.x, SPEC.resolution_m)
    rows, cols = slice(window.row0, window.row0 + window.rows), slice(window.col0, window.col0 + window.cols)
    data = np.frombuffer(grid.data, np.int8).reshape(window.rows, window.cols)
    np.testing.assert_array_equal(data, maps.occupancy_grid().data[rows, cols])


def test_nothing_is_built_while_nobody_listens(monkeypatch: pytest.MonkeyPatch) -> None:
    from twin.recording import foxglove_messages

    def refuse(*args: object, **kwargs: object) -> None:
        raise AssertionError("a message was built for nobody")

    for name in ("compressed_rgb", "raw_depth", "semantic_grid", "value_grid", "occupancy_grid", "frame_transform"):
        monkeypatch.setattr(foxglove_messages, name, refuse)
    maps = FinderMaps(SPEC, HashingEmbedder(), TARGETS)
    with LiveRecorder(port=0) as rec:
        _record(rec, maps, range(2))
        rec.record_metrics({"success": True})


def test_close_stops_the_server_and_the_recorder(tmp_path: Path) -> None:
    rec = LiveRecorder(port=0)
    port = rec.port
    with _connect(port) as ws:
        assert json.loads(ws.recv(timeout=TIMEOUT_S))["op"] == "serverInfo"
    rec.close()
    rec.close()
    assert rec.closed and rec.server.closed
    assert _refused_soon(port)
    _, frame, _, odom = _step(0)
    with pytest.raises(RecordingClosedError):
        rec.record_step(0.0, frame, odom)
    # The old protocol name is refused at the handshake.
    with pytest.raises(InvalidStatus), LiveRecorder(port=0) as other:
        connect(f"ws://127.0.0.1:{other.port}", subprotocols=[Subprotocol("foxglove.websocket.v1")], proxy=None,
                open_timeout=TIMEOUT_S).close()


def test_a_taken_port_or_a_bad_one_is_one_sentence() -> None:
    with LiveRecorder(port=0) as rec, pytest.raises(LiveServerError, match=f"127.0.0.1:{rec.port}"):
        LiveRecorder(port=rec.port)
    with pytest.raises(ConfigError, match="port"):
        LiveRecorder(port=70000)


def test_serving_and_recording_at_once_fills_the_file_without_a_client(tmp_path: Path) -> None:
    path = tmp_path / "tee.mcap"
    maps = FinderMaps(SPEC, HashingEmbedder(), TARGETS)
    with LiveRecorder(port=0, also=[McapSink(path)]) as rec:
        assert isinstance(rec.sink, TeeSink)
        _record(rec, maps, range(STEPS))
        rec.record_metrics({"success": True})
    summary = channel_summaries(path)
    assert summary["/tf"].message_count == summary["/map/occupancy"].message_count == STEPS
    assert summary["/metrics"].message_count == 1


def _demo_args(*argv: str) -> argparse.Namespace:
    from twin.commands import demo

    parser = argparse.ArgumentParser()
    demo.register(parser.add_subparsers())
    return parser.parse_args(["demo", *argv])


def test_demo_live_options_make_a_live_recorder_that_also_records(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from twin.commands.recording_options import open_recording

    path = tmp_path / "demo.mcap"
    with ExitStack() as stack:
        assert open_recording(stack, _demo_args("--record", str(path))) == path  # MCAP only: the episode opens it
        assert open_recording(stack, _demo_args()) is None
        rec = open_recording(stack, _demo_args("--live", "--live-port", "0", "--live-host", "127.0.0.1",
                                               "--record", str(path)))
        assert isinstance(rec, LiveRecorder) and isinstance(rec.sink, TeeSink) and path.is_file()
        assert f"ws://127.0.0.1:{rec.port}" in capsys.readouterr().out
        with _connect(rec.port) as ws:
            assert json.loads(ws.recv(timeout=TIMEOUT_S))["op"] == "serverInfo"
    assert rec.closed
    with pytest.raises(ConfigError, match="--live"):
        open_recording(ExitStack(), _demo_args("--live-port", "9000"))


@pytest.mark.slow
def test_demo_live_runs_an_episode(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    args = _demo_args("--steps", "2", "--live", "--live-port", "0",
                      "--record", str(tmp_path / "d.mcap"), "--out", str(tmp_path / "out"))
    assert args.func(args) == 0
    assert "ws://127.0.0.1:" in capsys.readouterr().out
    assert channel_summaries(tmp_path / "d.mcap")["/tf"].message_count == 2
