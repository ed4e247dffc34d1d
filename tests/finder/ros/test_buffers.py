"""The robot's buffers (odometry history, tf tree, stamped queues) and topic names, hand-computed."""

from __future__ import annotations

import math

import numpy as np
import pytest

from finder.errors import ConfigError
from finder.geometry import R_BODY_OPTICAL, make_transform, rot_z
from finder.ros.buffers import OdometryHistory, OdometrySample, StampedQueue, TransformTree, turtlebot2_camera_mount
from finder.ros.topics import RosTopics
from finder.types import Pose2D


def test_odometry_interpolates_across_the_wrap() -> None:
    history = OdometryHistory(10)
    history.add(OdometrySample(1.0, Pose2D(0.0, 0.0, math.radians(170.0)), 0.0, 0.0))
    history.add(OdometrySample(2.0, Pose2D(2.0, -1.0, math.radians(-170.0)), 0.0, 0.0))
    pose = history.pose_at(1.25, tolerance_s=0.0)
    assert pose is not None
    assert (pose.x_m, pose.y_m) == pytest.approx((0.5, -0.25))
    assert math.degrees(pose.yaw_rad) == pytest.approx(175.0)  # the short way round through 180
    assert history.pose_at(2.05, tolerance_s=0.1) == Pose2D(2.0, -1.0, math.radians(-170.0))
    assert history.pose_at(2.5, tolerance_s=0.1) is None  # not yet
    assert history.pose_at(0.5, tolerance_s=0.1) is None  # no longer
    history.add(OdometrySample(0.5, Pose2D(9.0, 9.0, 0.0), 0.0, 0.0))  # a restarted driver
    assert history.latest is not None and history.latest.stamp_s == 0.5 and history.pose_at(1.5, 0.0) is None


def test_stamped_queue_nearest() -> None:
    queue = StampedQueue(3)
    for t in (1.0, 1.1, 1.2, 1.3):
        queue.add(t, f"m{t}")
    assert len(queue) == 3 and queue.latest == (1.3, "m1.3")
    assert queue.nearest(1.14, 0.05) == (1.1, "m1.1")
    assert queue.nearest(1.0, 0.05) is None  # dropped, and 1.1 is too far


def test_tf_chain_through_a_common_ancestor() -> None:
    tree = TransformTree()
    T_odom_base = make_transform(rot_z(0.5), (3.0, 1.0, 0.0))
    T_base_link = make_transform(np.eye(3), (0.0, 0.0, 0.0102))
    T_link_cam = make_transform(R_BODY_OPTICAL, (-0.087, -0.0125, 0.287))
    tree.set("odom", "base_footprint", T_odom_base)
    tree.set("base_footprint", "base_link", T_base_link)
    tree.set("base_link", "camera_rgb_optical_frame", T_link_cam)
    T = tree.lookup("base_footprint", "camera_rgb_optical_frame")
    assert T is not None and np.allclose(T, T_base_link @ T_link_cam)
    assert np.allclose(T, turtlebot2_camera_mount())  # the TurtleBot2's own chain
    back = tree.lookup("camera_rgb_optical_frame", "odom")
    assert back is not None and np.allclose(back, np.linalg.inv(T_odom_base @ T_base_link @ T_link_cam))
    assert tree.lookup("base_footprint", "map") is None
    tree.set("a", "b", np.eye(4))
    tree.set("b", "a", np.eye(4))  # a cycle ends the walk
    assert tree.lookup("base_footprint", "a") is None


def test_camera_mount_height_and_axes() -> None:
    T = turtlebot2_camera_mount()
    assert T[:3, 3] == pytest.approx((-0.087, -0.0125, 0.0102 + 0.287))
    assert T[:3, 2] == pytest.approx((1.0, 0.0, 0.0))  # optical z looks forward
    assert T[:3, 0] == pytest.approx((0.0, -1.0, 0.0))  # optical x to the right


def test_topic_types_for_ros1_and_ros2() -> None:
    topics = RosTopics()
    assert topics.message_type("bumper") == "kobuki_msgs/BumperEvent"
    assert RosTopics(ros2=True).message_type("odometry") == "nav_msgs/msg/Odometry"
    assert RosTopics(ros2=True).message_type("bumper") == "kobuki_ros_interfaces/msg/BumperEvent"
    assert topics.topic("depth") == "/camera/depth_registered/image_raw"
    with pytest.raises(ConfigError, match="share a topic"):
        RosTopics(rgb="/camera/depth_registered/image_raw")
    with pytest.raises(ConfigError, match="RosTopics has no topic 'laser'"):
        topics.message_type("laser")
    with pytest.raises(ConfigError, match=r"RosTopics\.odometry"):
        RosTopics(odometry="")
