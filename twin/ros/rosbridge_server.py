"""A rosbridge v2 protocol server (JSON over WebSocket), so that a rosbridge client drives the twin as it
drives a robot running ``rosbridge_server``.

Supported operations (rosbridge_suite's ROSBRIDGE_PROTOCOL.md): ``advertise`` / ``unadvertise`` /
``publish`` from clients (delivered to the server's ``on_message`` callbacks and to every client
subscribed to the topic, the sender included, as ROS delivers them), ``subscribe`` / ``unsubscribe``
with ``throttle_rate`` (ms) and ``queue_length`` per client (:mod:`twin.ros.client_session`), latched
topics (the last message goes to each new subscriber, until its publisher unadvertises or leaves),
``set_level`` and ``status``. ``call_service`` is answered with ``result: false``: the twin serves
topics only. Fragmentation and PNG / CBOR compression are not supported (a subscribe asking for
them is refused); relative topic names resolve in the root namespace (``odom`` is ``/odom``); a
client may publish on a topic it did not advertise. A message nobody subscribes to (and not latched)
is not even encoded.

Bad client input (not JSON, not an object, an unknown op, missing or ill-typed fields) is logged and
dropped, never raised; with ``set_level`` a client also gets ``status`` messages about it. No
``status`` is sent otherwise (roslibpy has no handler for them).

Threads: the server runs an asyncio loop in a background thread. ``publish`` and ``advertise`` may
be called from any thread (the simulation's): ``publish`` encodes a message once, in the caller's
thread, and every subscriber is sent the same bytes. ``on_message`` callbacks run on the server's
thread: keep them short (hand the message to a queue). Binds 127.0.0.1 unless given a host.
"""

from __future__ import annotations

import asyncio
import logging
import threading
from collections.abc import Callable
from contextlib import suppress
from types import TracebackType
from typing import Any

from websockets.asyncio.server import Server, ServerConnection, serve
from websockets.exceptions import ConnectionClosed

from finder.errors import ConfigError, FinderError
from twin.ros.bridge_protocol import SERVER_PUBLISHER, BridgeProtocol, MessageCallback, encode_publish, resolve_topic
from twin.ros.client_session import ClientSession

LOG = logging.getLogger(__name__)
MAX_MESSAGE_BYTES = 10_000_000  # incoming messages, rosbridge_server's default limit


class RosbridgeServer:
    """The server (see the module docstring). Use as a context manager; ``port=0`` picks a free port."""

    def __init__(self, host: str = "127.0.0.1", port: int = 9090, *, max_message_bytes: int = MAX_MESSAGE_BYTES,
                 compression: bool = False) -> None:
        """``compression``: offer permessage-deflate (costs a compression per client and message; off on a
        loopback or a fast link)."""
        if not 0 <= port <= 65535:
            raise ConfigError(f"port must be in 0..65535, got {port}")
        self.host = host
        self._port = port
        self._max_message_bytes = max_message_bytes
        self._compression = compression
        self._protocol = BridgeProtocol()  # touched on the loop thread only, but for counts and callbacks
        self._lock = threading.Lock()  # guards the server's topics (written by caller threads)
        self._server_topics: dict[str, tuple[str, bool]] = {}  # topic -> (type, latch)
        self._clients_changed = threading.Condition()
        self._loop: asyncio.AbstractEventLoop | None = None
        self._stop: asyncio.Event | None = None
        self._thread: threading.Thread | None = None
        self._start_error: BaseException | None = None

    # -- lifecycle ------------------------------------------------------------------------------
    @property
    def port(self) -> int:
        """The bound port once started (the requested one before)."""
        return self._port

    @property
    def url(self) -> str:
        return f"ws://{self.host}:{self._port}"

    def start(self, timeout_s: float = 10.0) -> None:
        if self._thread is not None:
            raise FinderError("the rosbridge server was already started")
        ready = threading.Event()
        self._thread = threading.Thread(target=self._run, args=(ready,), name="rosbridge-server", daemon=True)
        self._thread.start()
        if not ready.wait(timeout_s):
            raise FinderError(f"the rosbridge server did not start within {timeout_s} s")
        if self._start_error is not None:
            raise FinderError(f"cannot listen on {self.host}:{self._port}: {self._start_error}") from self._start_error

    def close(self, timeout_s: float = 10.0) -> None:
        """Close every connection and stop the server; safe to call more than once."""
        loop, stop, thread = self._loop, self._stop, self._thread
        if loop is not None and stop is not None and not loop.is_closed():
            with suppress(RuntimeError):  # the loop closed meanwhile
                loop.call_soon_threadsafe(stop.set)
        if thread is not None and thread is not threading.current_thread():
            thread.join(timeout_s)

    def __enter__(self) -> RosbridgeServer:
        self.start()
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()

    def _run(self, ready: threading.Event) -> None:
        loop = asyncio.new_event_loop()
        self._loop = loop
        try:
            loop.run_until_complete(self._main(ready))
        finally:
            loop.close()
            ready.set()

    async def _main(self, ready: threading.Event) -> None:
        self._stop = asyncio.Event()
        try:
            server: Server = await serve(self._serve_client, self.host, self._port, max_size=self._max_message_bytes,
                                         compression="deflate" if self._compression else None)
        except OSError as error:
            self._start_error = error
            ready.set()
            return
        self._port = int(server.sockets[0].getsockname()[1])
        ready.set()
        await self._stop.wait()
        server.close()
        await server.wait_closed()

    # -- the twin's API (any thread) ------------------------------------------------------------------
    @property
    def client_count(self) -> int:
        return len(self._protocol.sessions)

    def subscriber_count(self, topic: str) -> int:
        """Clients subscribed to ``topic`` now (a publisher may skip work nobody receives)."""
        return self._protocol.subscribers.get(resolve_topic(topic), 0)

    def wait_for_clients(self, count: int = 1, timeout_s: float | None = None) -> bool:
        """Block until at least ``count`` clients are connected; False on timeout."""
        with self._clients_changed:
            return self._clients_changed.wait_for(lambda: len(self._protocol.sessions) >= count, timeout_s)

    def advertise(self, topic: str, type: str, latch: bool = False, qos: str | None = None) -> None:
        """Announce a topic the server publishes; ``latch`` (or the ``latched`` QoS kind of
        :mod:`finder.ros.qos`; the others are DDS's): new subscribers get its last message."""
        latch = latch or qos == "latched"
        topic = resolve_topic(topic)
        with self._lock:
            known = self._server_topics.get(topic)
            if known is not None and known[0] != type:
                raise ConfigError(f"topic {topic} is advertised as {known[0]}, not {type}")
            self._server_topics[topic] = (type, latch)
        self._call(self._protocol.register_server_topic, topic, type)

    def publish(self, topic: str, type: str, msg: dict[str, Any]) -> None:
        """Send ``msg`` (ROS 1 JSON) to every subscriber of ``topic``, advertising it on first use."""
        topic = resolve_topic(topic)
        with self._lock:
            known = self._server_topics.get(topic)
        if known is None:
            self.advertise(topic, type)
            known = (type, False)
        elif known[0] != type:
            raise ConfigError(f"topic {topic} is advertised as {known[0]}, not {type}")
        latch = known[1]
        if not latch and self._protocol.subscribers.get(topic, 0) == 0:
            return  # nobody would receive it
        self._call(self._protocol.fan_out, topic, encode_publish(topic, msg), SERVER_PUBLISHER if latch else None)

    def on_message(self, topic: str, callback: MessageCallback, type: str | None = None) -> None:
        """Call ``callback(msg)`` (on the server's thread) for each message a client publishes on ``topic``
        (``type`` is the client's to say over rosbridge)."""
        self._protocol.add_callback(resolve_topic(topic), callback)

    def sync(self) -> None:
        """Nothing to wait for: one WebSocket keeps the order of what is sent on it."""

    def _call(self, function: Callable[..., None], *args: Any) -> None:
        loop = self._loop
        if loop is None or self._thread is None:
            raise FinderError("the rosbridge server is not running: start it (or use it as a context manager)")
        try:
            loop.call_soon_threadsafe(function, *args)
        except RuntimeError:  # closed: the twin may publish while it shuts down
            LOG.debug("rosbridge server closed: %s dropped", getattr(function, "__name__", function))

    # -- loop thread ------------------------------------------------------------------------------
    async def _serve_client(self, connection: ServerConnection) -> None:
        session = self._protocol.connect(_peer(connection))
        self._notify_clients()
        LOG.info("rosbridge client %s connected", session.peer)
        writer = asyncio.create_task(self._write(connection, session))
        try:
            async for raw in connection:
                self._protocol.receive(session, raw)
        except ConnectionClosed:
            pass
        finally:
            writer.cancel()
            with suppress(asyncio.CancelledError):
                await writer
            self._protocol.disconnect(session)
            self._notify_clients()
            LOG.info("rosbridge client %s disconnected", session.peer)

    async def _write(self, connection: ServerConnection, session: ClientSession) -> None:
        """Send the client's queued messages, oldest first, as the throttles allow."""
        loop = asyncio.get_running_loop()
        try:
            while True:
                item, wait_s = session.next_due(loop.time())
                if item is None:
                    session.wake.clear()
                    with suppress(TimeoutError):
                        await asyncio.wait_for(session.wake.wait(), wait_s)
                    continue
                await connection.send(item.payload, text=True)
        except ConnectionClosed:
            return  # the reader sees the close too and cleans up
        except Exception:  # a bug: drop this client rather than leave it connected and unserved
            LOG.exception("rosbridge server: sending to %s failed", session.peer)
            await connection.close(1011, "internal error")

    def _notify_clients(self) -> None:
        with self._clients_changed:
            self._clients_changed.notify_all()


def _peer(connection: ServerConnection) -> str:
    address = connection.remote_address
    return f"{address[0]}:{address[1]}" if isinstance(address, tuple) and len(address) >= 2 else str(address)
