"""One ROS 2 participant over rclpy (DDS): the method's end of the door when ``--robot ros2``.

:class:`Ros2Connection` has the interface of :class:`finder.ros.bridge.RosbridgeConnection`
(subscribe, advertise, publish plain-dict messages, notice a lost robot, close without hanging), so
:class:`finder.ros.robot.RosRobot` drives a robot the same way over either. Messages cross as the
dicts of :mod:`finder.ros.messages` through :mod:`finder.ros.ros2_messages`; each topic gets the QoS
of :mod:`finder.ros.qos`.

DDS has no connection to open: the robot is "connected" once a publisher of its odometry is
discovered (within the connect timeout), and "lost" when the last one goes (a twin that exits, or
whose participant's lease runs out). A topic already on the graph with another message type than
the door expects is refused with its name and both types, since DDS would silently never match it.

The domain is ``ROS_DOMAIN_ID`` (0 without it); ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` keeps
discovery on this machine. rclpy (the ``ros2`` extra) is imported when a connection is made; its
signal handlers are not installed, so Ctrl-C stays the command's own.
"""

from __future__ import annotations

import logging
import os
import threading
import time
from collections.abc import Callable
from typing import Any

from finder.errors import FinderError
from finder.ros.bridge import RobotConnectionError
from finder.ros.fields import RosMessageError
from finder.ros.qos import QosKind, rclpy_profile
from finder.ros.ros2_messages import dict_to_ros2, ros2_message_class, ros2_to_dict, type_name_of

LOGGER = logging.getLogger(__name__)
Callback = Callable[[dict[str, Any]], None]
GRAPH_POLL_S = 0.1
ACK_TIMEOUT_S = 1.0  # on close: how long the last commands and reports may take to be acknowledged
LIST_TOPICS = "`ros2 topic list -t` (or `finder topics` where ROS 2 is only the project's wheels)"


def domain_id() -> int:
    """``ROS_DOMAIN_ID`` of the environment (0 without it), or a FinderError for a malformed one."""
    text = os.environ.get("ROS_DOMAIN_ID", "").strip()
    if not text:
        return 0
    if not text.isdigit() or not 0 <= int(text) <= 232:
        raise FinderError(f"ROS_DOMAIN_ID must be an integer in [0, 232], got {text!r}")
    return int(text)


def rclpy_module() -> Any:
    """rclpy, or a FinderError saying how to install it."""
    try:
        import rclpy
        import rclpy.executors
    except ImportError as error:
        raise FinderError(f"talking ROS 2 needs rclpy ({error}); install the project's 'ros2' extra (`make install`"
                          " does): pip install 'finder-twin[ros2]'") from None
    return rclpy


class Ros2Node:
    """An rclpy node in a context of its own, spun on a background thread; ``close`` ends both."""

    def __init__(self, name: str) -> None:
        rclpy = rclpy_module()
        from rclpy.signals import SignalHandlerOptions

        self.domain_id = domain_id()
        self.context = rclpy.context.Context()
        rclpy.init(context=self.context, domain_id=self.domain_id, signal_handler_options=SignalHandlerOptions.NO)
        try:
            self.node = rclpy.create_node(name, context=self.context, enable_rosout=False,
                                          start_parameter_services=False)
            self._executor = rclpy.executors.SingleThreadedExecutor(context=self.context)
            self._executor.add_node(self.node)
        except BaseException:
            self.context.try_shutdown()
            raise
        self._closed = False
        self._spinner = threading.Thread(target=self._spin, name=f"{name}-ros2", daemon=True)
        self._spinner.start()

    @property
    def url(self) -> str:
        """How errors and banners name where this node is."""
        return f"ros2 (ROS_DOMAIN_ID {self.domain_id})"

    def _spin(self) -> None:
        from rclpy.executors import ExternalShutdownException

        while self.context.ok() and not self._closed:
            try:
                self._executor.spin_once(timeout_sec=0.05)
            except ExternalShutdownException:
                return
            except Exception:  # a callback's bug must not stop every other topic; a dead context ends the loop
                if self.context.ok() and not self._closed:
                    LOGGER.exception("a ROS 2 callback failed on node %s", self.node.get_name())

    def topic_types(self) -> dict[str, list[str]]:
        """The graph's topics and their message types, as discovered so far."""
        return dict(self.node.get_topic_names_and_types())

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        self._spinner.join(timeout=2.0)
        try:
            self._executor.shutdown(timeout_sec=1.0)
            self.node.destroy_node()
        finally:
            self.context.try_shutdown()


def endpoint_types(node: Ros2Node, topic: str, publishers: bool = True) -> list[str]:
    """The message types of the other nodes' publishers (or subscribers) of ``topic``."""
    own = node.node.get_name()
    infos = (node.node.get_publishers_info_by_topic(topic) if publishers
             else node.node.get_subscriptions_info_by_topic(topic))
    return sorted({info.topic_type for info in infos if info.node_name != own})


def check_topic_type(node: Ros2Node, topic: str, message_type: str, publishers: bool = True) -> None:
    """A RosMessageError if other nodes publish (or subscribe to) ``topic`` as a type other than ``message_type``."""
    types = endpoint_types(node, topic, publishers)
    if types and message_type not in types:
        raise RosMessageError(f"{topic} carries {', '.join(types)}, not {message_type}: the door would never hear "
                              f"it; remap the topic with --door ({LIST_TOPICS} lists the topics and their types)")


class Ros2Connection:
    """The method's participant (see the module docstring). ``robot_topic`` / ``robot_type``: the topic whose
    publisher is the robot (its odometry); ``on_drop`` is called (on the graph thread) when it goes."""

    def __init__(self, robot_topic: str, robot_type: str, connect_timeout_s: float, on_drop: Callable[[], None],
                 name: str = "finder") -> None:
        self._node = Ros2Node(name)
        self.url = self._node.url
        self._robot_topic, self._robot_type = robot_topic, robot_type
        self._connect_timeout_s = connect_timeout_s
        self._on_drop = on_drop
        self._closing = False
        self._closed = False
        self._subscriptions: dict[str, Any] = {}
        self._publishers: dict[str, tuple[Any, Any]] = {}  # topic -> (publisher, message class)
        self._watch: threading.Thread | None = None

    @property
    def node(self) -> Ros2Node:
        return self._node

    def await_robot(self) -> None:
        """Wait for the robot's odometry publisher (a RobotConnectionError naming the domain if none comes), then
        check every topic of the door against the graph's types and start watching for the robot to go."""
        deadline = time.monotonic() + self._connect_timeout_s
        while self.robot_publishers() == 0:
            check_topic_type(self._node, self._robot_topic, self._robot_type)  # on the graph, but not as odometry
            if time.monotonic() > deadline:
                if endpoint_types(self._node, self._robot_topic):  # there, of the right type, but not matched
                    raise RobotConnectionError(
                        f"{self._robot_topic} is published on ROS_DOMAIN_ID {self._node.domain_id} but its QoS does "
                        "not match the door's: `finder run --lockstep` needs `finder serve --lockstep` (latched "
                        "state), and the door reads odometry reliably")
                raise RobotConnectionError(
                    f"no publisher of {self._robot_topic} on ROS_DOMAIN_ID {self._node.domain_id} within "
                    f"{self._connect_timeout_s:g} s: is the robot's base driver (or `finder serve --transport ros2`) "
                    f"running on this domain? {LIST_TOPICS} lists what is published")
            time.sleep(GRAPH_POLL_S)
        for topic, subscription in self._subscriptions.items():
            check_topic_type(self._node, topic, type_name_of(subscription.msg_type))
        for topic, (_, cls) in self._publishers.items():
            check_topic_type(self._node, topic, type_name_of(cls), publishers=False)
        self._watch = threading.Thread(target=self._watch_robot, name="finder-ros2-graph", daemon=True)
        self._watch.start()

    def robot_publishers(self) -> int:
        """The robot's odometry publishers this connection has matched."""
        subscription = self._subscriptions.get(self._robot_topic)
        if subscription is not None:
            return int(subscription.get_publisher_count())
        return int(self._node.node.count_publishers(self._robot_topic))

    def _watch_robot(self) -> None:
        while not self._closing:
            time.sleep(GRAPH_POLL_S * 2.0)
            if self._closing:
                return
            try:
                gone = self.robot_publishers() == 0
            except Exception:  # the node is being destroyed
                return
            if gone:
                LOGGER.warning("the robot's %s publisher left ROS_DOMAIN_ID %d", self._robot_topic,
                               self._node.domain_id)
                self._closing = True
                self._on_drop()
                return

    @property
    def is_connected(self) -> bool:
        return not self._closing

    def describe(self, topic: str) -> str:
        """What the graph knows of ``topic``, for an error about it."""
        types = endpoint_types(self._node, topic)
        if not types:
            return f"nobody publishes {topic} on ROS_DOMAIN_ID {self._node.domain_id} ({LIST_TOPICS} lists the topics)"
        return f"{topic} is published as {', '.join(types)} (expected by its subscription: a QoS or type mismatch?)"

    def subscribe(self, topic: str, message_type: str, callback: Callback, queue_length: int = 0,
                  qos: QosKind = "reliable") -> None:
        """Receive ``topic`` as dicts (``queue_length`` is rosbridge's; over DDS the QoS kind sets the depth)."""
        cls = ros2_message_class(message_type)

        def on_message(msg: Any) -> None:
            try:
                callback(ros2_to_dict(msg))
            except Exception:  # a bug in a callback must not kill the executor
                LOGGER.exception("handling a message on %s failed", topic)

        self._subscriptions[topic] = self._node.node.create_subscription(cls, topic, on_message, rclpy_profile(qos))

    def advertise(self, topic: str, message_type: str, qos: QosKind = "reliable") -> None:
        cls = ros2_message_class(message_type)
        self._publishers[topic] = (self._node.node.create_publisher(cls, topic, rclpy_profile(qos)), cls)

    def publish(self, topic: str, message: dict[str, Any]) -> None:
        """Send ``message`` on an advertised topic (a RobotConnectionError once the robot is gone)."""
        if self._closing:
            raise RobotConnectionError(f"the robot on {self.url} is gone or the connection was closed")
        publisher, cls = self._publishers[topic]
        publisher.publish(dict_to_ros2(cls, message, topic))

    def close(self, timeout_s: float = ACK_TIMEOUT_S) -> None:
        """Let the robot acknowledge what was sent last (the final stop and status), then leave the graph."""
        if self._closed:
            return
        self._closed = self._closing = True
        from rclpy.duration import Duration

        for publisher, _ in self._publishers.values():
            try:
                publisher.wait_for_all_acked(Duration(seconds=timeout_s))
            except Exception as error:  # nobody left to acknowledge: nothing to wait for
                LOGGER.debug("waiting for acknowledgements: %s", error)
        self._node.close()

