"""What clients send the served twin, decoded on the server's thread and queued, in arrival order, for the
simulation thread: velocity commands, the targets the method declares found, and its status.

A malformed message is logged and dropped (the client's problem, never the twin's crash).
"""

from __future__ import annotations

import logging
import queue
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from finder.ros.messages import (
    FoundReport,
    RosMessageError,
    StatusReport,
    found_from_message,
    status_from_message,
    twist_to_command,
)
from finder.ros.topics import RosTopics
from finder.types import VelocityCommand
from twin.ros.bridge_protocol import MessageCallback
from twin.ros.topic_server import TopicServer

LOG = logging.getLogger(__name__)


@dataclass(frozen=True)
class Command:
    command: VelocityCommand


@dataclass(frozen=True)
class Claim:
    report: FoundReport


@dataclass(frozen=True)
class Status:
    report: StatusReport


Event = Command | Claim | Status


class Inbox:
    """The served twin's incoming events (thread-safe: filled by the server, emptied by the simulation)."""

    def __init__(self) -> None:
        self._queue: queue.Queue[Event] = queue.Queue()

    def listen(self, server: TopicServer, topics: RosTopics) -> None:
        """Take the velocity, found and status topics of ``server``."""
        server.on_message(topics.velocity, self._on_velocity(topics.velocity), topics.message_type("velocity"))
        server.on_message(topics.found, self._on_found(topics.found), topics.message_type("found"))
        server.on_message(topics.status, self._on_status(topics.status), topics.message_type("status"))

    def get(self, timeout_s: float | None = None) -> Event | None:
        """The next event, waiting up to ``timeout_s`` (None: not at all); None when there is none."""
        try:
            return self._queue.get(block=timeout_s is not None, timeout=timeout_s)
        except queue.Empty:
            return None

    def put(self, event: Event) -> None:
        self._queue.put(event)

    def _on_velocity(self, topic: str) -> MessageCallback:
        return self._handler(topic, lambda msg: Command(twist_to_command(msg, topic)), "velocity command")

    def _on_found(self, topic: str) -> MessageCallback:
        return self._handler(topic, lambda msg: Claim(found_from_message(msg, topic)), "found claim")

    def _on_status(self, topic: str) -> MessageCallback:
        return self._handler(topic, lambda msg: Status(status_from_message(msg, topic)), "status")

    def _handler(self, topic: str, event_of: Callable[[dict[str, Any]], Event], what: str) -> MessageCallback:
        """A callback queueing the event a message on ``topic`` makes; a malformed one is logged and dropped."""

        def on_message(msg: dict[str, Any]) -> None:
            try:
                self.put(event_of(msg))
            except RosMessageError as error:
                LOG.warning("%s dropped: %s", what, error)

        return on_message
