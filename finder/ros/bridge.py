"""One rosbridge v2 connection over roslibpy's asyncio transport: connect within a timeout, subscribe,
publish, notice a dropped connection, close without hanging.

roslibpy (the ``ros`` extra) is imported when a connection is made, so the method's modules import
without it. Its asyncio transport runs every connection of the process on one background event
loop thread; callbacks run there and must be quick (the robot only stores what arrives). The
transport retries a failed connection with a growing delay: here it may retry until the connect
timeout, and never after a connection was made (a dropped robot is an error, not a silent
reconnect that resumes an old command stream).
"""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable
from typing import Any
from urllib.parse import urlsplit

from finder.errors import ConfigError, FinderError

LOGGER = logging.getLogger(__name__)
Callback = Callable[[dict[str, Any]], None]


class RobotConnectionError(FinderError, ConnectionError):
    """The robot cannot be reached, or its connection was lost."""


class RobotTimeoutError(FinderError, TimeoutError):
    """Something the robot should publish did not arrive in time (the message names the topic)."""


ROS2 = "ros2"  # the address of a robot reached over ROS 2 (DDS) instead of rosbridge


def check_url(url: str) -> str:
    """``url`` if it is ``ros2`` or a ``ws://`` or ``wss://`` address with a host, else a ConfigError naming it."""
    if url == ROS2:
        return url
    try:
        parts = urlsplit(url)
        _ = parts.port  # a malformed port raises here
    except ValueError as error:
        raise ConfigError(f"the robot's address {url!r} is not a URL ({error})") from None
    if parts.scheme not in ("ws", "wss") or not parts.hostname:
        raise ConfigError(f"the robot's address must be ws://HOST:PORT (rosbridge, usually port 9090) or ros2 (ROS 2 "
                          f"over DDS), got {url!r}")
    return url


def _roslibpy() -> Any:
    try:
        import roslibpy  # type: ignore[import-untyped]
        import roslibpy.core  # type: ignore[import-untyped]
    except ImportError as error:
        raise FinderError(f"talking to a robot over rosbridge needs roslibpy ({error}); install the 'ros' extra: "
                          "pip install 'finder-twin[ros]'") from None
    return roslibpy


class RosbridgeConnection:
    """A connected rosbridge client. ``on_drop`` is called (on the transport's thread) if the connection
    is lost other than by :meth:`close`."""

    def __init__(self, url: str, connect_timeout_s: float, on_drop: Callable[[], None]) -> None:
        roslibpy = _roslibpy()
        self.url = check_url(url)
        self._lib = roslibpy
        self._on_drop = on_drop
        self._closing = False
        self._topics: dict[str, Any] = {}
        self._publish_lock = threading.Lock()  # one publisher at a time (roslibpy's message ids are not atomic)
        self._ros = roslibpy.Ros(url, transport="asyncio")  # a full URL as host, no port
        try:
            self._ros.run(timeout=connect_timeout_s)
        except roslibpy.core.RosTimeoutError:
            self._abandon()
            raise RobotConnectionError(f"no rosbridge answered at {url} within {connect_timeout_s:g} s: is the robot "
                                       "on and rosbridge_server running (roslaunch rosbridge_server "
                                       "rosbridge_websocket.launch)?") from None
        self._ros.factory.maxRetries = 0  # this instance only: no reconnect after a drop
        self._ros.on("close", self._closed)

    def _abandon(self) -> None:
        """Give up a connection attempt: no more retries, and a late success is closed at once."""
        self._closing = True
        self._ros.factory.maxRetries = 0
        self._ros.on("ready", lambda proto: proto.send_close())
        if self._ros.is_connected:
            self._ros.close(timeout=1.0)

    def _closed(self, _proto: Any) -> None:
        if not self._closing:
            LOGGER.warning("the rosbridge connection to %s was lost", self.url)
            self._on_drop()

    @property
    def is_connected(self) -> bool:
        return bool(self._ros.is_connected) and not self._closing

    def await_robot(self) -> None:
        """Nothing to wait for: rosbridge answered when the connection was made."""

    def describe(self, topic: str) -> str:
        """What is known of ``topic`` beyond its silence: nothing, over rosbridge."""
        return ""

    def subscribe(self, topic: str, message_type: str, callback: Callback, queue_length: int = 0,
                  qos: str = "reliable") -> None:
        """Receive ``topic``; ``queue_length`` 1 lets the bridge drop all but the newest message for a slow reader
        (``qos`` is DDS's: rosbridge's own applies)."""

        def guarded(message: dict[str, Any]) -> None:
            try:
                callback(message)
            except Exception:  # a bug in a callback must not kill the transport's loop
                LOGGER.exception("handling a message on %s failed", topic)

        subscriber = self._lib.Topic(self._ros, topic, message_type, queue_length=queue_length,
                                     reconnect_on_close=False)
        subscriber.subscribe(guarded)
        self._topics[f"sub:{topic}"] = subscriber

    def advertise(self, topic: str, message_type: str, qos: str = "reliable") -> None:
        publisher = self._lib.Topic(self._ros, topic, message_type, reconnect_on_close=False)
        with self._publish_lock:
            publisher.advertise()
        self._topics[f"pub:{topic}"] = publisher

    def publish(self, topic: str, message: dict[str, Any]) -> None:
        """Send ``message`` on an advertised topic (a RobotConnectionError once the connection is gone)."""
        if not self.is_connected:
            raise RobotConnectionError(f"the connection to the robot at {self.url} is closed or was lost")
        with self._publish_lock:
            self._topics[f"pub:{topic}"].publish(self._lib.Message(message))

    def close(self, timeout_s: float = 2.0) -> None:
        """Close the connection (messages published before are sent first); never raises, never hangs."""
        if self._closing:
            return
        self._closing = True
        self._ros.factory.maxRetries = 0
        try:
            if self._ros.is_connected:
                self._ros.close(timeout=timeout_s)
        except Exception as error:  # a transport that fails to close is left to the process's end
            LOGGER.warning("closing the rosbridge connection to %s: %s", self.url, error)
