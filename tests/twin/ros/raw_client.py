"""A raw rosbridge client for the tests (the sync ``websockets`` client), and bounded waiting."""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from typing import Any

from websockets.sync.client import ClientConnection, connect

RECV_TIMEOUT_S = 5.0


def wait_until(predicate: Callable[[], bool], timeout_s: float = 30.0, what: str = "the condition") -> None:
    """Poll until ``predicate`` holds. The bound catches a hang, not slowness: a loaded machine (a benchmark
    beside `make test`) once took over 5 s to notice a client dropped in the middle of 12 MB of sends."""
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout_s} s waiting for {what}")
        time.sleep(0.005)


class RawClient:
    """JSON in, JSON out, over one WebSocket connection to the server on 127.0.0.1."""

    def __init__(self, port: int) -> None:
        self.connection: ClientConnection = connect(f"ws://127.0.0.1:{port}", open_timeout=5, close_timeout=2,
                                                    max_size=None, legacy=True)

    def send(self, message: dict[str, Any] | str | bytes) -> None:
        self.connection.send(message if isinstance(message, str | bytes) else json.dumps(message))

    def recv(self, timeout_s: float = RECV_TIMEOUT_S) -> dict[str, Any]:
        message = json.loads(self.connection.recv(timeout=timeout_s))
        assert isinstance(message, dict)
        return message

    def recv_all(self, quiet_s: float = 0.3, limit: int = 1000) -> list[dict[str, Any]]:
        """Every message until none came for ``quiet_s`` (at most ``limit``)."""
        out: list[dict[str, Any]] = []
        while len(out) < limit:
            try:
                out.append(self.recv(quiet_s))
            except TimeoutError:
                break
        return out

    def subscribe(self, topic: str, **options: Any) -> None:
        self.send({"op": "subscribe", "topic": topic, **options})

    def close(self) -> None:
        self.connection.close()

    def __enter__(self) -> RawClient:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
