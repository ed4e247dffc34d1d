"""What a TurtleBot2 publishes, from the twin's robot, through a :class:`twin.ros.topic_server.TopicServer`
(rosbridge or ROS 2).

Odometry (nav_msgs/Odometry, ``odom`` -> ``base_footprint``) with the same transform on ``/tf``, bumper
events (kobuki_msgs/BumperEvent, on press and release), the Kinect's RGB (rgb8), registered depth
(16UC1 mm like the openni driver, or 32FC1 m) and RGB camera info, ``/tf_static`` latched
(``base_footprint`` -> the camera's optical frame, the robot's mount; ``map`` -> ``odom``, the identity:
odometry starts at the true start pose), the building's occupancy on ``/map`` (latched) and
``/clock``. Every name comes from :class:`finder.ros.topics.RosTopics`; the messages from
:mod:`finder.ros.messages`; each topic's QoS over DDS from :func:`finder.ros.qos.topic_qos`.
``lockstep``: odometry, camera and clock are latched, so a client that subscribes late still gets
the current state (nothing moves until the client commands, so it must see where it stands first),
and the clock goes out only once the step's other messages have reached the client
(:meth:`TopicServer.sync`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from finder.geometry import FloatArray
from finder.ros.messages import (
    PRESSED,
    RELEASED,
    bumper_event,
    bumper_from_bearing,
    clock_message,
    depth_to_image,
    intrinsics_to_camera_info,
    odometry_message,
    rgb_to_image,
    tf_message,
    transform_stamped,
)
from finder.ros.qos import CAMERA_FIELDS, topic_qos
from finder.ros.topics import RosTopics
from finder.types import OdometryReading, RgbdFrame
from twin.ros.topic_server import TopicServer

DEPTH_ENCODINGS = ("16UC1", "32FC1")


class RobotTopics:
    """Publishes the robot's messages (see the module docstring); remembers the bumper to report changes."""

    def __init__(self, server: TopicServer, topics: RosTopics, depth_encoding: str = "16UC1",
                 lockstep: bool = False) -> None:
        if depth_encoding not in DEPTH_ENCODINGS:
            raise ValueError(f"depth encoding must be one of {', '.join(DEPTH_ENCODINGS)}, got {depth_encoding!r}")
        self._server = server
        self._topics = topics
        self._depth_encoding = depth_encoding
        self._lockstep = lockstep
        self._pressed: int | None = None  # the bumper pressed at the last odometry
        for name in ("odometry", *CAMERA_FIELDS, "clock", "bumper", "tf", "tf_static", "map"):
            server.advertise(topics.topic(name), topics.message_type(name), qos=topic_qos(name, lockstep, reader=False))

    def tf_static(self, stamp_s: float, T_footprint_optical: FloatArray) -> None:
        """The camera mount, and the map frame on the odometry's start (odometry starts at the true pose)."""
        topics = self._topics
        mount = transform_stamped(stamp_s, topics.base_frame, topics.camera_frame, T_footprint_optical, topics.ros2)
        start = transform_stamped(stamp_s, topics.map_frame, topics.odom_frame, np.eye(4), topics.ros2)
        self._publish("tf_static", tf_message([mount, start]))

    def map(self, message: dict[str, Any]) -> None:
        """The building's occupancy (:func:`twin.ros.map_message.occupancy_message`), once: it is latched."""
        self._publish("map", message)

    def odometry(self, reading: OdometryReading) -> None:
        """The odometry, then a bumper event for each bumper released or pressed since the last one."""
        topics = self._topics
        self._publish("odometry", odometry_message(reading.stamp_s, reading.pose, reading.linear_mps,
                                                   reading.angular_radps, topics.odom_frame, topics.base_frame,
                                                   topics.ros2))
        base = transform_stamped(reading.stamp_s, topics.odom_frame, topics.base_frame, reading.pose.as_matrix(),
                                 topics.ros2)
        self._publish("tf", tf_message([base]))
        pressed = bumper_from_bearing(reading.bumper_bearing_rad) if reading.bumper_pressed else None
        if pressed == self._pressed:
            return
        if self._pressed is not None:
            self._publish("bumper", bumper_event(self._pressed, RELEASED))
        if pressed is not None:
            self._publish("bumper", bumper_event(pressed, PRESSED))
        self._pressed = pressed

    def frame(self, frame: RgbdFrame) -> None:
        """RGB, depth and camera info of one Kinect frame, stamped with its capture time."""
        topics, stamp_s, frame_id = self._topics, frame.stamp_s, self._topics.camera_frame
        self._publish("rgb", rgb_to_image(frame.rgb, stamp_s, frame_id, topics.ros2))
        self._publish("depth", depth_to_image(frame.depth_m, stamp_s, frame_id, self._depth_encoding, topics.ros2))
        self._publish("camera_info", intrinsics_to_camera_info(frame.intrinsics, stamp_s, frame_id, topics.ros2))

    def clock(self, t_s: float) -> None:
        """The clock, last of a step: in lockstep, once the step's messages have reached the client."""
        if self._lockstep:
            self._server.sync()
        self._publish("clock", clock_message(t_s, self._topics.ros2))

    def camera_subscribed(self) -> bool:
        """Whether any client listens to a camera topic (real-time serving renders only then)."""
        return any(self._server.subscriber_count(self._topics.topic(name)) for name in CAMERA_FIELDS)

    def _publish(self, topic_field: str, msg: dict[str, Any]) -> None:
        self._server.publish(self._topics.topic(topic_field), self._topics.message_type(topic_field), msg)
