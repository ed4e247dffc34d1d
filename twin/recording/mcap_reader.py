"""Reading a recording back: protobuf channels decoded to messages, JSON channels to Python values."""

from __future__ import annotations

import json
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory


@dataclass(frozen=True)
class RecordedMessage:
    topic: str
    schema_name: str
    log_time_ns: int
    value: Any  # a protobuf message, or the parsed JSON value


@dataclass(frozen=True)
class ChannelSummary:
    topic: str
    schema_name: str
    message_encoding: str
    message_count: int


def channel_summaries(path: str | Path) -> dict[str, ChannelSummary]:
    """Topic -> schema and message count, from the file's summary section (needs a finished file)."""
    with Path(path).open("rb") as f:
        summary = make_reader(f).get_summary()
        if summary is None or summary.statistics is None:
            raise ValueError(f"{path} has no summary section (was the recording closed?)")
        counts = summary.statistics.channel_message_counts
        out = {}
        for cid, ch in summary.channels.items():
            schema = summary.schemas.get(ch.schema_id)
            name = schema.name if schema is not None else ""
            out[ch.topic] = ChannelSummary(ch.topic, name, ch.message_encoding, counts.get(cid, 0))
        return out


def read_messages(path: str | Path, topics: Iterable[str] | None = None) -> Iterator[RecordedMessage]:
    """Every message (of ``topics``, if given) in log-time order."""
    factory = DecoderFactory()
    with Path(path).open("rb") as f:
        reader = make_reader(f)
        decoders: dict[int, Callable[[bytes], Any]] = {}
        for schema, channel, message in reader.iter_messages(topics=topics, log_time_order=True):
            decode = decoders.get(channel.id)
            if decode is None:
                decode = _decoder(factory, channel.message_encoding, schema)
                decoders[channel.id] = decode
            name = schema.name if schema is not None else ""
            yield RecordedMessage(channel.topic, name, message.log_time, decode(message.data))


def _decoder(factory: DecoderFactory, encoding: str, schema: Any) -> Callable[[bytes], Any]:
    if encoding == "json":
        return json.loads
    decode = factory.decoder_for(encoding, schema)
    if decode is None:
        raise ValueError(f"no decoder for message encoding {encoding!r}")
    return decode
