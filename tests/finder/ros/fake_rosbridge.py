"""A small fake rosbridge v2 server for the tests: websockets on loopback, its own event loop thread."""

from __future__ import annotations

import asyncio
import json
import threading
import time
from collections.abc import Callable
from typing import Any

from websockets.asyncio import server as websockets_server

Handler = Callable[["FakeRosbridge", str, dict[str, Any]], None]
SubscribeHandler = Callable[["FakeRosbridge", str], None]


def eventually(ready: Callable[[], bool], timeout_s: float = 3.0) -> bool:
    """Poll ``ready`` until it holds or ``timeout_s`` passes."""
    deadline = time.monotonic() + timeout_s
    while not ready():
        if time.monotonic() > deadline:
            return False
        time.sleep(0.01)
    return True


class FakeRosbridge:
    """Enough of rosbridge v2: records the client's operations, forwards published messages to subscribers.
    ``on_publish(server, topic, msg)`` runs on the server's thread for every message the client publishes,
    ``on_subscribe(server, topic)`` for every subscription."""

    def __init__(self, on_publish: Handler | None = None, on_subscribe: SubscribeHandler | None = None) -> None:
        self.on_publish = on_publish
        self.on_subscribe = on_subscribe
        self.ops: list[dict[str, Any]] = []
        self.subscribed: set[str] = set()
        self.changed = threading.Condition()
        self._queues: list[asyncio.Queue[str | None]] = []
        self._loop = asyncio.new_event_loop()
        self._ready = threading.Event()
        self._stop: asyncio.Event | None = None
        self.port = 0
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()
        assert self._ready.wait(5.0), "the fake rosbridge did not start"

    @property
    def url(self) -> str:
        return f"ws://127.0.0.1:{self.port}"

    def _run(self) -> None:
        asyncio.set_event_loop(self._loop)
        self._loop.run_until_complete(self._serve())

    async def _serve(self) -> None:
        self._stop = asyncio.Event()
        async with websockets_server.serve(self._connection, "127.0.0.1", 0) as server:
            self.port = server.sockets[0].getsockname()[1]
            self._ready.set()
            await self._stop.wait()

    async def _connection(self, ws: Any) -> None:
        queue: asyncio.Queue[str | None] = asyncio.Queue()
        self._queues.append(queue)

        async def writer() -> None:
            while (text := await queue.get()) is not None:
                await ws.send(text)
            await ws.close()

        task = asyncio.ensure_future(writer())
        try:
            async for raw in ws:
                op = json.loads(raw)
                with self.changed:
                    self.ops.append(op)
                    if op["op"] == "subscribe":
                        self.subscribed.add(op["topic"])
                    self.changed.notify_all()
                if op["op"] == "publish" and self.on_publish is not None:
                    self.on_publish(self, op["topic"], op["msg"])
                if op["op"] == "subscribe" and self.on_subscribe is not None:
                    self.on_subscribe(self, op["topic"])
        except Exception:  # the client went away
            pass
        finally:
            self._queues.remove(queue)
            task.cancel()

    # -- the test's side (any thread) ---------------------------------------------------------------
    def publish(self, topic: str, msg: dict[str, Any]) -> None:
        text = json.dumps({"op": "publish", "topic": topic, "msg": msg})
        if topic in self.subscribed:
            for queue in list(self._queues):
                self._loop.call_soon_threadsafe(queue.put_nowait, text)

    def drop_clients(self) -> None:
        for queue in list(self._queues):
            self._loop.call_soon_threadsafe(queue.put_nowait, None)

    def wait_for(self, ready: Callable[[], bool], timeout_s: float = 3.0) -> bool:
        with self.changed:
            return self.changed.wait_for(ready, timeout_s)

    def wait_subscribed(self, *topics: str) -> None:
        assert self.wait_for(lambda: set(topics) <= self.subscribed), f"not subscribed to {topics}"

    def published(self, topic: str) -> list[dict[str, Any]]:
        with self.changed:
            return [op["msg"] for op in self.ops if op["op"] == "publish" and op["topic"] == topic]

    def stop(self) -> None:
        if self._stop is not None:
            self._loop.call_soon_threadsafe(self._stop.set)
        self._thread.join(5.0)
