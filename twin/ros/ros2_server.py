"""The served twin's topics on the ROS 2 graph itself: an rclpy node over DDS, with the interface of
:class:`twin.ros.rosbridge_server.RosbridgeServer` (:class:`twin.ros.topic_server.TopicServer`).

``finder serve --transport ros2`` publishes through it what a TurtleBot2 on ROS 2 publishes, so that
``ros2 topic echo``, rviz2, ``ros2 bag`` or a user's own rclpy node see the twin as they would see the
robot. Messages are the dicts of :mod:`finder.ros.messages`, converted by
:mod:`finder.ros.ros2_messages`; each publisher has the QoS kind the caller names
(:mod:`finder.ros.qos`).

"Clients" are the nodes that publish to a topic the twin listens to (``on_message``): the method's
velocity commands and reports. :meth:`sync` waits until every reliable subscriber has acknowledged what
was published, so that in lockstep the step's odometry, bumper events and frame are in the method's
hands before the step's clock (DDS keeps no order between topics). Fast DDS acknowledges on its
writers' heartbeats, every 3 s by default: a lockstep server loads ``fastdds_lockstep.xml`` (a 5 ms
heartbeat) unless ``FASTDDS_DEFAULT_PROFILES_FILE`` already names a profile of the user's.
:meth:`start` refuses to serve where another node already publishes the twin's odometry topic on the
same domain: two twins on one graph would drive each other's robot.
"""

from __future__ import annotations

import logging
import os
import threading
import time
from collections.abc import Callable
from pathlib import Path
from types import TracebackType
from typing import Any

from finder.errors import ConfigError, FinderError
from finder.ros.dds import LIST_TOPICS, Ros2Node
from finder.ros.fields import RosMessageError
from finder.ros.qos import QosKind, rclpy_profile
from finder.ros.ros2_messages import dict_to_ros2, ros2_message_class, ros2_to_dict

LOG = logging.getLogger(__name__)
MessageCallback = Callable[[dict[str, Any]], None]
DISCOVERY_S = 1.0  # how long start() listens for another twin before serving (discovery on one machine: ms)
POLL_S = 0.05
SYNC_TIMEOUT_S = 5.0
PROFILES_VARIABLE = "FASTDDS_DEFAULT_PROFILES_FILE"
LOCKSTEP_PROFILES = Path(__file__).with_name("fastdds_lockstep.xml")


class Ros2Server:
    """The twin's ROS 2 node (see the module docstring). Use as a context manager."""

    def __init__(self, claimed_topic: str = "/odom", lockstep: bool = False, node_name: str = "finder_twin",
                 discovery_s: float = DISCOVERY_S) -> None:
        self._claimed_topic = claimed_topic
        self._lockstep = lockstep
        self._discovery_s = discovery_s
        self._node_name = node_name
        self._node: Ros2Node | None = None
        self._lock = threading.Lock()
        self._publishers: dict[str, tuple[Any, Any, QosKind]] = {}  # topic -> (publisher, class, qos)
        self._subscriptions: dict[str, Any] = {}

    # -- lifecycle ------------------------------------------------------------------------------
    @property
    def domain_id(self) -> int:
        return self._ready().domain_id

    @property
    def url(self) -> str:
        return self._ready().url

    def start(self) -> None:
        if self._node is not None:
            raise FinderError("the ROS 2 server was already started")
        node = self._lockstep_node() if self._lockstep else Ros2Node(self._node_name)
        try:
            deadline = time.monotonic() + self._discovery_s
            while time.monotonic() < deadline:
                if node.node.count_publishers(self._claimed_topic) > 0:
                    raise ConfigError(
                        f"another node already publishes {self._claimed_topic} on ROS_DOMAIN_ID {node.domain_id} (a "
                        "twin or a robot): serve on another domain (ROS_DOMAIN_ID=N finder serve ..., and the same "
                        f"for finder run); {LIST_TOPICS} shows who is there")
                time.sleep(POLL_S)
        except BaseException:
            node.close()
            raise
        self._node = node

    def _lockstep_node(self) -> Ros2Node:
        """The node, its writers on the lockstep profile: Fast DDS reads the profile file named by the variable
        once per process, at its first participant (a process that already has one keeps its profile)."""
        if os.environ.get(PROFILES_VARIABLE):
            LOG.info("%s is set: its Fast DDS profile applies (a lockstep step waits for acknowledgements on its "
                     "heartbeat period)", PROFILES_VARIABLE)
            return Ros2Node(self._node_name)
        os.environ[PROFILES_VARIABLE] = str(LOCKSTEP_PROFILES)
        try:
            return Ros2Node(self._node_name)
        finally:
            del os.environ[PROFILES_VARIABLE]

    def close(self) -> None:
        node, self._node = self._node, None
        with self._lock:
            self._publishers.clear()
            self._subscriptions.clear()
        if node is not None:
            node.close()

    def __enter__(self) -> Ros2Server:
        self.start()
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()

    def _ready(self) -> Ros2Node:
        if self._node is None:
            raise FinderError("the ROS 2 server is not running: start it (or use it as a context manager)")
        return self._node

    # -- the twin's API (any thread) ------------------------------------------------------------------
    @property
    def client_count(self) -> int:
        """How many nodes at least are there for the twin: the most that publish to one topic it listens to (the
        method's commands and reports) or subscribe to one it publishes (a watcher such as rviz2)."""
        with self._lock:
            counts = [int(s.get_publisher_count()) for s in self._subscriptions.values()]
            counts += [int(p.get_subscription_count()) for p, _, _ in self._publishers.values()]
        return max(counts, default=0)

    def subscriber_count(self, topic: str) -> int:
        with self._lock:
            entry = self._publishers.get(topic)
        return 0 if entry is None else int(entry[0].get_subscription_count())

    def wait_for_clients(self, count: int = 1, timeout_s: float | None = None) -> bool:
        deadline = None if timeout_s is None else time.monotonic() + timeout_s
        while self.client_count < count:
            if deadline is not None and time.monotonic() >= deadline:
                return False
            time.sleep(POLL_S)
        return True

    def advertise(self, topic: str, type: str, latch: bool = False, qos: QosKind | None = None) -> None:
        """Create the publisher of ``topic`` (``qos`` None: ``latched`` if ``latch``, else ``reliable``)."""
        kind: QosKind = qos or ("latched" if latch else "reliable")
        node = self._ready()
        with self._lock:
            known = self._publishers.get(topic)
            if known is not None:
                if known[1] is not ros2_message_class(type):
                    raise ConfigError(f"topic {topic} is advertised as another type than {type}")
                return
            cls = ros2_message_class(type)
            self._publishers[topic] = (node.node.create_publisher(cls, topic, rclpy_profile(kind)), cls, kind)

    def publish(self, topic: str, type: str, msg: dict[str, Any]) -> None:
        """Send ``msg`` on ``topic`` (advertised on first use); once closed, nothing (the twin may publish while
        it shuts down)."""
        if self._node is None:
            LOG.debug("ROS 2 server closed: a message on %s dropped", topic)
            return
        with self._lock:
            known = self._publishers.get(topic)
        if known is None:
            self.advertise(topic, type)
            with self._lock:
                known = self._publishers[topic]
        publisher, cls, kind = known
        if kind != "latched" and publisher.get_subscription_count() == 0:
            return  # nobody would receive it
        publisher.publish(dict_to_ros2(cls, msg, topic))

    def on_message(self, topic: str, callback: MessageCallback, type: str | None = None) -> None:
        """Call ``callback(msg)`` (on the node's thread) for each message another node publishes on ``topic``."""
        if type is None:
            raise ConfigError(f"a ROS 2 subscription needs the message type of {topic}")
        cls = ros2_message_class(type)

        def on_message(message: Any) -> None:
            try:
                callback(ros2_to_dict(message))
            except RosMessageError as error:
                LOG.warning("a message on %s dropped: %s", topic, error)
            except Exception:  # a bug must not leave the twin deaf to every later message
                LOG.exception("handling a message on %s failed", topic)

        subscription = self._ready().node.create_subscription(cls, topic, on_message, rclpy_profile("reliable"))
        with self._lock:
            self._subscriptions[topic] = subscription

    def sync(self, timeout_s: float = SYNC_TIMEOUT_S) -> None:
        """Wait until every reliable subscriber has acknowledged everything published so far (all of them within
        ``timeout_s`` together; one that does not is named in a warning: that step's order is then not sure)."""
        from rclpy.duration import Duration

        with self._lock:
            publishers = [publisher for publisher, _, kind in self._publishers.values() if kind != "sensor"]
        deadline = time.monotonic() + timeout_s
        for publisher in publishers:
            left = max(0.0, deadline - time.monotonic())
            if not publisher.wait_for_all_acked(Duration(seconds=left)):
                LOG.warning("a subscriber of %s did not acknowledge within %.1f s: this step's messages may reach "
                            "it after its clock", publisher.topic_name, timeout_s)
