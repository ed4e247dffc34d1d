"""Reading a recording back: protobuf channels decoded to messages, JSON channels to Python values;
recovering the part of a recording whose writer was killed before ``close``."""

from __future__ import annotations

import json
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mcap.exceptions import EndOfFile, McapError
from mcap.reader import make_reader
from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import Writer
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
        try:
            summary = make_reader(f).get_summary()
        except McapError as exc:  # a cut file: the footer bytes are message data
            raise ValueError(f"{path} has no readable summary section (see recover_recording)") from exc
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


def recover_recording(src: str | Path, dst: str | Path) -> int:
    """Copy the complete records of a recording cut short (a killed process: no summary, no footer)
    into a finished file at ``dst``; returns the number of messages saved.

    Only the chunks that reached the disk survive: a recorder flushes after every ``record_step``,
    so what is lost is at most the chunk that was still open.
    """
    schemas: dict[int, int] = {}
    channels: dict[int, int] = {}
    count = 0
    with Path(src).open("rb") as f, Path(dst).open("wb") as out:
        writer = Writer(out)
        writer.start(profile="", library="finder-twin recover_recording")
        try:
            for record in StreamReader(f, skip_magic=False).records:
                if isinstance(record, Schema) and record.id not in schemas:
                    schemas[record.id] = writer.register_schema(record.name, record.encoding, record.data)
                elif isinstance(record, Channel) and record.id not in channels:
                    schema_id = schemas.get(record.schema_id, 0)
                    channels[record.id] = writer.register_channel(
                        record.topic, record.message_encoding, schema_id, dict(record.metadata)
                    )
                elif isinstance(record, Message) and record.channel_id in channels:
                    writer.add_message(
                        channels[record.channel_id], record.log_time, record.data, record.publish_time, record.sequence
                    )
                    count += 1
        except (EndOfFile, McapError):
            pass  # the cut: everything before it is kept
        finally:
            writer.finish()
    return count
