"""What the served twin needs of its transport: :class:`TopicServer`, which both the rosbridge server
(:class:`twin.ros.rosbridge_server.RosbridgeServer`) and the ROS 2 node
(:class:`twin.ros.ros2_server.Ros2Server`) are."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol


class TopicServer(Protocol):
    """Publish the robot's topics and hear the method's, as plain-dict messages (:mod:`finder.ros.messages`)."""

    @property
    def url(self) -> str: ...

    @property
    def client_count(self) -> int:
        """How many clients (rosbridge connections, or ROS 2 nodes publishing to the twin) are there now."""
        ...

    def subscriber_count(self, topic: str) -> int: ...

    def wait_for_clients(self, count: int = 1, timeout_s: float | None = None) -> bool: ...

    def advertise(self, topic: str, type: str, latch: bool = False, qos: Any = None) -> None: ...

    def publish(self, topic: str, type: str, msg: dict[str, Any]) -> None: ...

    def on_message(self, topic: str, callback: Callable[[dict[str, Any]], None], type: str | None = None) -> None: ...

    def sync(self) -> None:
        """Return once what was published has reached its reliable subscribers (before a lockstep step's clock)."""
        ...
