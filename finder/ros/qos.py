"""The quality of service of each of the robot's topics over ROS 2 (DDS), for both ends of the door.

Four kinds, after ROS 2's own conventions:

- ``sensor``: best effort, volatile, the last 5 (ROS 2's sensor-data profile). The twin's camera streams
  in real time; the method reads cameras and the clock this way, which matches a publisher of either
  reliability.
- ``reliable``: reliable, volatile, the last 10. Odometry, bumper events, velocity commands, the
  method's reports.
- ``latched``: reliable, transient local, the last 1 (ROS 1's latching): ``/tf_static`` and ``/map``,
  and in lockstep the state the method waits for (odometry, the camera, the clock), because a
  lockstep twin publishes each step's state once, and a state lost is an episode stalled.
- ``tf``: reliable, volatile, the last 100 (tf2's broadcaster).
- ``tf_static``: reliable, transient local, the last 100 (tf2's static listener): a robot has several
  static broadcasters, and a reader of depth 1 could lose one's transforms to another's.

rclpy is imported only by :func:`rclpy_profile`, so the choices are testable without it.
"""

from __future__ import annotations

from typing import Any, Literal

QosKind = Literal["sensor", "reliable", "latched", "tf", "tf_static"]
DEPTHS: dict[QosKind, int] = {"sensor": 5, "reliable": 10, "latched": 1, "tf": 100, "tf_static": 100}
CAMERA_FIELDS = ("rgb", "depth", "camera_info")
LOCKSTEP_STATE = ("odometry", *CAMERA_FIELDS, "clock")  # what a lockstep step publishes once


def topic_qos(topic_field: str, lockstep: bool, reader: bool) -> QosKind:
    """The QoS of a topic of :class:`finder.ros.topics.RosTopics` (or ``map``): as the twin publishes it, or,
    with ``reader``, as the method (or the twin, for what the method sends) subscribes to it. The two differ
    where a reader asks less than the publisher gives: the clock best effort in real time (any clock
    matches), tf_static with tf2's deeper history."""
    if lockstep and topic_field in LOCKSTEP_STATE:
        return "latched"
    if topic_field == "tf_static":
        return "tf_static" if reader else "latched"
    if topic_field == "map":
        return "latched"
    if topic_field in CAMERA_FIELDS or (reader and topic_field == "clock"):
        return "sensor"
    return "tf" if topic_field == "tf" else "reliable"



def rclpy_profile(kind: QosKind) -> Any:
    """The rclpy QoSProfile of a kind."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    reliability = ReliabilityPolicy.BEST_EFFORT if kind == "sensor" else ReliabilityPolicy.RELIABLE
    durable = kind in ("latched", "tf_static")
    durability = DurabilityPolicy.TRANSIENT_LOCAL if durable else DurabilityPolicy.VOLATILE
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=DEPTHS[kind], reliability=reliability,
                      durability=durability)
