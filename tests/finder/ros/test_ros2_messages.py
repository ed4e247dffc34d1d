"""The dicts of finder.ros.messages <-> rclpy messages: every message the door carries survives the round trip,
and a dict that does not fit its type is one RosMessageError naming the field."""

from __future__ import annotations

import numpy as np
import pytest

from finder.errors import FinderError
from finder.ros import messages as m
from finder.ros.fields import RosMessageError
from finder.ros.qos import topic_qos
from finder.types import CameraIntrinsics, Pose2D, VelocityCommand

r2 = pytest.importorskip("finder.ros.ros2_messages")
pytest.importorskip("rclpy")


def round_trip(type_name: str, message: dict[str, object]) -> dict[str, object]:
    cls = r2.ros2_message_class(type_name)
    return dict(r2.ros2_to_dict(r2.dict_to_ros2(cls, message)))


def test_odometry_twist_and_clock_keep_their_values() -> None:
    odom = round_trip("nav_msgs/msg/Odometry", m.odometry_message(12.5, Pose2D(1.0, -2.0, 0.75), 0.3, -0.2, ros2=True))
    stamp, pose, v, w = m.odometry_pose_twist(odom)
    assert (stamp, v, w) == (12.5, 0.3, -0.2)
    assert (pose.x_m, pose.y_m) == (1.0, -2.0) and pose.yaw_rad == pytest.approx(0.75, abs=1e-15)
    assert odom["child_frame_id"] == "base_footprint" and odom["pose"]["covariance"] == [0.0] * 36  # type: ignore[index]
    twist = round_trip("geometry_msgs/msg/Twist", m.twist_message(VelocityCommand(0.25, -1.5)))
    assert m.twist_to_command(twist) == VelocityCommand(0.25, -1.5)
    assert m.clock_to_s(round_trip("rosgraph_msgs/msg/Clock", m.clock_message(3.1, ros2=True))) == 3.1


def test_images_and_camera_info_cross_as_bytes() -> None:
    rgb = np.arange(4 * 3 * 3, dtype=np.uint8).reshape(4, 3, 3)
    image = round_trip("sensor_msgs/msg/Image", m.rgb_to_image(rgb, 1.0, "cam", ros2=True))
    assert isinstance(image["data"], bytes) and len(image["data"]) == 36
    assert (m.image_to_rgb(image) == rgb).all()
    depth = np.array([[0.0, 1.234], [3.5, np.nan]])
    for encoding in ("16UC1", "32FC1"):  # millimetres, or float32 metres; invalid is 0 either way
        out = m.image_to_depth_m(round_trip("sensor_msgs/msg/Image", m.depth_to_image(depth, 1.0, "cam", encoding,
                                                                                     ros2=True)))
        assert out.ravel().tolist() == pytest.approx([0.0, 1.234, 3.5, 0.0], abs=1e-6)
    intrinsics = CameraIntrinsics(320, 240, 285.0, 286.0, 160.5, 119.5)
    info = round_trip("sensor_msgs/msg/CameraInfo", m.intrinsics_to_camera_info(intrinsics, 1.0, "cam", ros2=True))
    assert m.camera_info_to_intrinsics(info) == intrinsics


def test_a_dict_that_does_not_fit_names_the_field() -> None:
    odometry = r2.ros2_message_class("nav_msgs/msg/Odometry")
    cases = {
        "pose.pose.position.x: expected a number": {"pose": {"pose": {"position": {"x": "a"}}}},
        "child_frame_id: expected a string": {"child_frame_id": 3},
        "header.stamp.sec: expected an integer in [-2147483648, 2147483647]": {"header": {"stamp": {"sec": 2**40}}},
        "pose.covariance: expected 36 values, got 3": {"pose": {"covariance": [0.0] * 3}},
        "has no field 'posx'": {"posx": 1.0},
    }
    for fragment, bad in cases.items():
        with pytest.raises(RosMessageError, match=fragment.replace("[", r"\[").replace("]", r"\]")):
            r2.dict_to_ros2(odometry, bad)
    with pytest.raises(RosMessageError, match="not base64"):
        r2.dict_to_ros2(r2.ros2_message_class("sensor_msgs/msg/Image"), {"data": "not base64!"})


def test_unknown_types_are_clear_errors() -> None:
    with pytest.raises(RosMessageError, match="package/msg/Name"):
        r2.ros2_message_class("nav_msgs/Odometry")
    with pytest.raises(FinderError, match="'no_such_msgs' is not installed"):
        r2.ros2_message_class("no_such_msgs/msg/Thing")
    with pytest.raises(RosMessageError, match="has no message 'Odometr'"):
        r2.ros2_message_class("nav_msgs/msg/Odometr")


def test_qos_of_each_topic() -> None:
    # real time: cameras best effort, state reliable, static frames and the map latched
    assert [topic_qos(f, False, reader=False) for f in ("rgb", "odometry", "clock", "tf", "tf_static", "map")] == [
        "sensor", "reliable", "reliable", "tf", "latched", "latched"]
    # the method reads cameras and the clock best effort (matching any publisher), odometry reliably
    assert [topic_qos(f, False, reader=True) for f in ("depth", "clock", "odometry", "bumper", "tf_static")] == [
        "sensor", "sensor", "reliable", "reliable", "tf_static"]  # tf2's static listener keeps 100
    # lockstep: every step's state latched on both ends, the rest as in real time
    state = ("odometry", "rgb", "depth", "camera_info", "clock")
    assert {topic_qos(f, True, reader=False) for f in state} == {"latched"}
    assert {topic_qos(f, True, reader=True) for f in state} == {"latched"}
    assert (topic_qos("bumper", True, reader=False), topic_qos("velocity", True, reader=True)) == (
        "reliable", "reliable")
