"""``LiveRecorder``: the recording's channels served live to Foxglove over the Foxglove SDK's WebSocket server.

The same topics and schemas as the MCAP file (see :mod:`twin.recording.mcap_writer`), stamped with
simulated time: open ``ws://HOST:PORT`` in Foxglove ("Open connection" -> Foxglove WebSocket).
The server speaks the ``foxglove.sdk.v1`` subprotocol. It binds loopback unless a host is given.

Cheap with nobody watching: the SDK routes a channel's messages only to the clients subscribed to
it (``Channel.has_sinks()`` is false until one is), and the recorder asks before it builds a
message, so an unwatched step costs a few dictionary lookups, no JPEG and no grid packing.
A client that connects late sees the messages from then on (nothing is replayed).

Needs the ``live`` extra (``foxglove-sdk``) besides ``record``. Every sink uses its own SDK
``Context``, never the SDK's global one, so two recorders in one process do not share channels.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import foxglove
from google.protobuf.message import Message
from mcap_protobuf.schema import build_file_descriptor_set

from finder.errors import ConfigError, FinderError
from finder.geometry import FloatArray
from twin.recording.json_channel import OBJECT_SCHEMA, encode_json
from twin.recording.recorder import Recorder
from twin.recording.recorder_config import RecorderConfig
from twin.recording.sinks import MessageSink, RecordingClosedError, TeeSink

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8765


class LiveServerError(FinderError):
    """The live server could not start (the port is taken, the host does not resolve)."""


class LiveSink:
    """A Foxglove WebSocket server as a :class:`~twin.recording.sinks.MessageSink`; ``port=0`` takes a free port."""

    def __init__(self, host: str = DEFAULT_HOST, port: int = DEFAULT_PORT, name: str = "finder-twin") -> None:
        if not 0 <= port <= 65535:
            raise ConfigError(f"the live server's port must be in [0, 65535], not {port}")
        self.host = host
        self._context = foxglove.Context()
        try:
            self._server = foxglove.start_server(name=name, host=host, port=port, context=self._context)
        except RuntimeError as error:
            raise LiveServerError(f"cannot serve Foxglove live on {host}:{port}: {error}") from error
        self._port = self._server.port
        self._channels: dict[str, foxglove.Channel] = {}
        self._descriptor_sets: dict[str, bytes] = {}  # schema name -> serialized FileDescriptorSet
        self._closed = False

    @property
    def port(self) -> int:
        """The port the server is bound to (the one it chose when asked for port 0)."""
        return self._port

    @property
    def url(self) -> str:
        """What to open in Foxglove: ``ws://HOST:PORT``."""
        host = f"[{self.host}]" if ":" in self.host else self.host
        return f"ws://{host}:{self._port}"

    @property
    def closed(self) -> bool:
        return self._closed

    def close(self) -> None:
        """Unadvertise every channel and stop the server; safe to call more than once."""
        if self._closed:
            return
        self._closed = True
        try:
            for channel in self._channels.values():
                channel.close()
        finally:
            self._server.stop()

    def _check_open(self) -> None:
        if self._closed:
            raise RecordingClosedError(f"live server {self.url} is closed")

    def _protobuf_channel(self, topic: str, message_type: type[Message]) -> foxglove.Channel:
        channel = self._channels.get(topic)
        if channel is None:
            name = message_type.DESCRIPTOR.full_name
            data = self._descriptor_sets.get(name)
            if data is None:
                data = build_file_descriptor_set(message_type).SerializeToString()
                self._descriptor_sets[name] = data
            schema = foxglove.Schema(name=name, encoding="protobuf", data=data)
            channel = foxglove.Channel(topic, schema=schema, message_encoding="protobuf", context=self._context)
            self._channels[topic] = channel
        return channel

    def _json_channel(self, topic: str, schema_name: str) -> foxglove.Channel:
        channel = self._channels.get(topic)
        if channel is None:
            schema = foxglove.Schema(name=schema_name, encoding="jsonschema", data=OBJECT_SCHEMA)
            channel = foxglove.Channel(topic, schema=schema, message_encoding="json", context=self._context)
            self._channels[topic] = channel
        return channel

    def wants_protobuf(self, topic: str, message_type: type[Message]) -> bool:
        self._check_open()
        return self._protobuf_channel(topic, message_type).has_sinks()

    def wants_json(self, topic: str, schema_name: str) -> bool:
        self._check_open()
        return self._json_channel(topic, schema_name).has_sinks()

    def write_protobuf(self, topic: str, t_ns: int, message: Message) -> None:
        self._check_open()
        channel = self._protobuf_channel(topic, type(message))
        if channel.has_sinks():
            channel.log(message.SerializeToString(), log_time=t_ns)

    def write_json(self, topic: str, t_ns: int, value: Any, schema_name: str = "finder.Json") -> None:
        self._check_open()
        channel = self._json_channel(topic, schema_name)
        if channel.has_sinks():
            channel.log(encode_json(value), log_time=t_ns)

    def flush(self) -> None:
        """Nothing to flush: the server sends each message as it is logged."""
        self._check_open()


class LiveRecorder(Recorder):
    """Serves one episode live; the same ``record_step``/``record_metrics`` API as ``McapRecorder``.

    ``also``: more sinks that take every message too (e.g. an :class:`~twin.recording.mcap_writer.McapSink`
    to record while serving); the recorder owns them and closes them with the server.
    """

    def __init__(
        self,
        host: str = DEFAULT_HOST,
        port: int = DEFAULT_PORT,
        config: RecorderConfig | None = None,
        T_footprint_optical: FloatArray | None = None,
        also: Sequence[MessageSink] = (),
    ) -> None:
        try:
            self.server = LiveSink(host, port)
        except BaseException:
            if also:  # the recorder owns them, even when it never started
                TeeSink(also).close()
            raise
        super().__init__(TeeSink((*also, self.server)) if also else self.server, config, T_footprint_optical)

    def __enter__(self) -> LiveRecorder:
        return self

    @property
    def port(self) -> int:
        return self.server.port

    @property
    def url(self) -> str:
        return self.server.url

    def _describe(self) -> str:
        return self.server.url
