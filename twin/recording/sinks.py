"""Where recorded messages go: the ``MessageSink`` Protocol and ``TeeSink``, several sinks at once.

A sink takes finished messages per topic (one schema per topic, declared on first use) stamped
with simulated time in ns. ``wants_protobuf``/``wants_json`` declare a channel without a message
and say whether one would reach anybody now: a file always takes it, a live server only while a
client is subscribed, so the recorder builds (JPEG-encodes, packs) a message only when it is wanted.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Protocol

from google.protobuf.message import Message


class RecordingClosedError(RuntimeError):
    """A write was attempted on a closed recorder."""


class MessageSink(Protocol):
    def wants_protobuf(self, topic: str, message_type: type[Message]) -> bool:
        """Declare ``topic`` with the protobuf schema of ``message_type``; whether a message would be taken."""
        ...

    def wants_json(self, topic: str, schema_name: str) -> bool:
        """Declare ``topic`` as a JSON channel named ``schema_name``; whether a message would be taken."""
        ...

    def write_protobuf(self, topic: str, t_ns: int, message: Message) -> None: ...

    def write_json(self, topic: str, t_ns: int, value: Any, schema_name: str) -> None:
        """A JSON object (dataclasses, numpy values and NaN are converted, see ``json_channel``)."""
        ...

    def flush(self) -> None: ...

    def close(self) -> None:
        """Release the sink; safe to call more than once."""
        ...


class TeeSink:
    """Every message to every sink (e.g. an MCAP file and a live server); closes them all."""

    def __init__(self, sinks: Sequence[MessageSink]) -> None:
        if not sinks:
            raise ValueError("TeeSink needs at least one sink")
        self.sinks = tuple(sinks)

    def wants_protobuf(self, topic: str, message_type: type[Message]) -> bool:
        # Ask every sink (no short circuit): asking is what declares the channel on each.
        return any([sink.wants_protobuf(topic, message_type) for sink in self.sinks])

    def wants_json(self, topic: str, schema_name: str) -> bool:
        return any([sink.wants_json(topic, schema_name) for sink in self.sinks])

    def write_protobuf(self, topic: str, t_ns: int, message: Message) -> None:
        for sink in self.sinks:
            sink.write_protobuf(topic, t_ns, message)

    def write_json(self, topic: str, t_ns: int, value: Any, schema_name: str) -> None:
        for sink in self.sinks:
            sink.write_json(topic, t_ns, value, schema_name)

    def flush(self) -> None:
        for sink in self.sinks:
            sink.flush()

    def close(self) -> None:
        """Close every sink, even when one of them fails (the first error is raised after)."""
        errors: list[BaseException] = []
        for sink in self.sinks:
            try:
                sink.close()
            except Exception as error:  # each sink gets its close
                errors.append(error)
        if errors:
            raise errors[0]
