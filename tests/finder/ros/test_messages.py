"""rosbridge JSON <-> finder.types, with hand-computed expectations."""

from __future__ import annotations

import base64
import math
import struct

import numpy as np
import pytest

from finder.errors import FinderError
from finder.ros import messages as m
from finder.ros.fields import RosMessageError
from finder.types import CameraIntrinsics, Pose2D, VelocityCommand


def image(encoding: str, width: int, height: int, step: int, data: bytes, big: int = 0) -> dict[str, object]:
    return {"header": m.header(1.25, "camera_rgb_optical_frame"), "height": height, "width": width,
            "encoding": encoding, "is_bigendian": big, "step": step,
            "data": base64.b64encode(data).decode("ascii")}


def test_stamps_of_ros1_and_ros2() -> None:
    assert m.stamp_from_s(1.5) == {"secs": 1, "nsecs": 500_000_000}
    assert m.stamp_from_s(2.25, ros2=True) == {"sec": 2, "nanosec": 250_000_000}
    assert m.stamp_from_s(0.9999999999) == {"secs": 1, "nsecs": 0}  # rounded to the nanosecond, carried
    assert m.stamp_to_s({"secs": 3, "nsecs": 100_000_000}) == pytest.approx(3.1)
    assert m.stamp_to_s({"sec": 2, "nanosec": 250_000_000}) == 2.25
    assert m.header(0.5, "odom") == {"seq": 0, "stamp": {"secs": 0, "nsecs": 500_000_000}, "frame_id": "odom"}
    assert m.header(0.5, "odom", ros2=True) == {"stamp": {"sec": 0, "nanosec": 500_000_000}, "frame_id": "odom"}


def test_bgr8_with_row_padding() -> None:
    # 2x2 bgr8, 6 bytes of pixels + 2 bytes of padding per row
    rows = bytes([1, 2, 3, 4, 5, 6, 99, 99, 7, 8, 9, 10, 11, 12, 99, 99])
    rgb = m.image_to_rgb(image("bgr8", 2, 2, 8, rows))
    assert rgb.dtype == np.uint8 and rgb.shape == (2, 2, 3)
    assert rgb.tolist() == [[[3, 2, 1], [6, 5, 4]], [[9, 8, 7], [12, 11, 10]]]


@pytest.mark.parametrize(("encoding", "pixel", "expected"), [
    ("rgb8", [10, 20, 30], [10, 20, 30]), ("rgba8", [10, 20, 30, 255], [10, 20, 30]),
    ("bgra8", [10, 20, 30, 255], [30, 20, 10]), ("mono8", [77], [77, 77, 77]),
])
def test_colour_encodings(encoding: str, pixel: list[int], expected: list[int]) -> None:
    rgb = m.image_to_rgb(image(encoding, 1, 1, len(pixel), bytes(pixel)))
    assert rgb.tolist() == [[expected]]


def test_rgb_round_trip_and_list_data() -> None:
    rgb = np.arange(2 * 3 * 3, dtype=np.uint8).reshape(2, 3, 3)
    msg = m.rgb_to_image(rgb, 4.5, "cam")
    assert (msg["encoding"], msg["step"], msg["is_bigendian"], msg["header"]["frame_id"]) == ("rgb8", 9, 0, "cam")
    assert np.array_equal(m.image_to_rgb(msg), rgb)
    msg["data"] = list(rgb.tobytes())  # a bridge that sends uint8[] as a list of numbers
    assert np.array_equal(m.image_to_rgb(msg), rgb)


def test_16uc1_little_and_big_endian() -> None:
    values = (1000, 0, 2500, 65535)  # mm; 0 = no return
    little = image("16UC1", 2, 2, 4, struct.pack("<4H", *values))
    big = image("16UC1", 2, 2, 4, struct.pack(">4H", *values), big=1)
    expected = [[1.0, 0.0], [2.5, 65.535]]
    for msg in (little, big):
        depth = m.image_to_depth_m(msg)
        assert depth.dtype == np.float32
        np.testing.assert_array_equal(depth, np.array(expected, dtype=np.float32))
    # 0x03E8 = 1000 read in the wrong byte order is 0xE803 = 59395 mm: the flag matters
    wrong = image("16UC1", 1, 1, 2, struct.pack(">H", 1000), big=0)
    assert m.image_to_depth_m(wrong)[0, 0] == pytest.approx(59.395)


def test_16uc1_with_row_padding() -> None:
    data = struct.pack("<HHH", 500, 750, 0xFFFF) + struct.pack("<HHH", 1250, 0, 0xFFFF)  # 1 padding pixel per row
    assert m.image_to_depth_m(image("16UC1", 2, 2, 6, data)).tolist() == [[0.5, 0.75], [1.25, 0.0]]


def test_32fc1_invalid_values_become_zero() -> None:
    values = (1.5, math.nan, math.inf, -1.0)
    for big, fmt in ((0, "<4f"), (1, ">4f")):
        depth = m.image_to_depth_m(image("32FC1", 2, 2, 8, struct.pack(fmt, *values), big=big))
        assert depth.tolist() == [[1.5, 0.0], [0.0, 0.0]]


def test_depth_encoders() -> None:
    depth = np.array([[1.2344, 0.0], [np.nan, 70.0]])
    mm = m.depth_to_image(depth, 2.0, "cam")
    assert (mm["encoding"], mm["step"]) == ("16UC1", 4)
    assert struct.unpack("<4H", base64.b64decode(mm["data"])) == (1234, 0, 0, 65535)
    metres = m.depth_to_image(depth, 2.0, "cam", encoding="32FC1")
    raw = struct.unpack("<4f", base64.b64decode(metres["data"]))
    assert raw[0] == pytest.approx(1.2344) and math.isnan(raw[1]) and math.isnan(raw[2]) and raw[3] == 70.0
    np.testing.assert_array_equal(m.image_to_depth_m(metres), np.array([[1.2344, 0.0], [0.0, 70.0]], np.float32))


def test_camera_info_both_ways() -> None:
    info = {"height": 480, "width": 640, "K": [525.0, 0.0, 319.5, 0.0, 520.0, 239.5, 0.0, 0.0, 1.0]}
    assert m.camera_info_to_intrinsics(info) == CameraIntrinsics(640, 480, 525.0, 520.0, 319.5, 239.5)
    ros2 = {"height": 240, "width": 320, "k": [262.5, 0.0, 159.5, 0.0, 260.0, 119.5, 0.0, 0.0, 1.0]}
    assert m.camera_info_to_intrinsics(ros2) == CameraIntrinsics(320, 240, 262.5, 260.0, 159.5, 119.5)
    intrinsics = CameraIntrinsics(320, 240, 300.0, 310.0, 159.5, 119.5)
    msg = m.intrinsics_to_camera_info(intrinsics, 1.0, "cam")
    assert msg["K"] == [300.0, 0.0, 159.5, 0.0, 310.0, 119.5, 0.0, 0.0, 1.0]
    assert msg["P"] == [300.0, 0.0, 159.5, 0.0, 0.0, 310.0, 119.5, 0.0, 0.0, 0.0, 1.0, 0.0]
    assert msg["R"] == [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    assert (msg["D"], msg["distortion_model"]) == ([0.0] * 5, "plumb_bob")
    assert m.camera_info_to_intrinsics(msg) == intrinsics
    assert "k" in m.intrinsics_to_camera_info(intrinsics, 1.0, "cam", ros2=True)


def test_odometry_yaw_from_the_quaternion() -> None:
    s = math.sqrt(0.5)
    msg = m.odometry_message(3.0, Pose2D(1.0, -2.0, 0.0), 0.2, -0.5)
    msg["pose"]["pose"]["orientation"] = {"x": 0.0, "y": 0.0, "z": s, "w": s}  # 90 deg about z
    stamp, pose, v, w = m.odometry_pose_twist(msg)
    assert (stamp, pose.x_m, pose.y_m, v, w) == (3.0, 1.0, -2.0, 0.2, -0.5)
    assert pose.yaw_rad == pytest.approx(math.pi / 2)
    msg["pose"]["pose"]["orientation"] = {"x": 0.0, "y": 0.0, "z": 2.0, "w": -2.0}  # not normalised: -90 deg
    assert m.odometry_pose_twist(msg)[1].yaw_rad == pytest.approx(-math.pi / 2)
    back = m.odometry_message(7.5, Pose2D(0.5, 0.25, 3.0), 0.1, 0.3, ros2=True)
    assert (back["header"]["frame_id"], back["child_frame_id"]) == ("odom", "base_footprint")
    stamp, pose, _, _ = m.odometry_pose_twist(back)
    assert stamp == 7.5 and pose.yaw_rad == pytest.approx(3.0)


def test_twist_both_ways() -> None:
    msg = m.twist_message(VelocityCommand(0.3, -1.0))
    assert msg == {"linear": {"x": 0.3, "y": 0.0, "z": 0.0}, "angular": {"x": 0.0, "y": 0.0, "z": -1.0}}
    assert m.twist_to_command(msg) == VelocityCommand(0.3, -1.0)


def test_bumper_round_trip() -> None:
    assert (m.LEFT, m.CENTER, m.RIGHT, m.RELEASED, m.PRESSED) == (0, 1, 2, 0, 1)
    assert m.bumper_event(m.RIGHT, m.PRESSED) == {"bumper": 2, "state": 1}
    assert m.bumper_state({"bumper": 0, "state": 0}) == (m.LEFT, m.RELEASED)
    assert [m.bumper_bearing_rad(b) for b in (0, 1, 2)] == pytest.approx([math.pi / 3, 0.0, -math.pi / 3])
    for bumper in (m.LEFT, m.CENTER, m.RIGHT):
        assert m.bumper_from_bearing(m.bumper_bearing_rad(bumper)) == bumper
    assert (m.bumper_from_bearing(0.4), m.bumper_from_bearing(0.6), m.bumper_from_bearing(-1.2)) == (1, 0, 2)
    with pytest.raises(RosMessageError):
        m.bumper_event(3, 1)


def test_transforms_both_ways() -> None:
    optical = np.array([[0.0, 0.0, 1.0, 0.1], [-1.0, 0.0, 0.0, 0.2], [0.0, -1.0, 0.0, 0.3], [0.0, 0.0, 0.0, 1.0]])
    msg = m.transform_stamped(0.0, "camera_rgb_frame", "camera_rgb_optical_frame", optical)
    q = msg["transform"]["rotation"]
    assert (q["x"], q["y"], q["z"], q["w"]) == pytest.approx((-0.5, 0.5, -0.5, 0.5))  # the REP-103 optical rotation
    parent, child, T = m.transform_from_msg(msg)
    assert (parent, child) == ("camera_rgb_frame", "camera_rgb_optical_frame")
    assert np.allclose(T, optical)
    half_turn = np.diag([-1.0, -1.0, 1.0, 1.0])  # 180 deg about z: w = 0
    tf = m.tf_message([msg, m.transform_stamped(1.0, "/odom", "base_footprint", half_turn)])
    (_, _, _), (p2, c2, second) = m.transforms_in(tf)
    assert (p2, c2) == ("odom", "base_footprint") and np.allclose(second, half_turn)  # tf2 drops the leading "/"


def test_clock_and_reports() -> None:
    assert m.clock_message(12.5) == {"clock": {"secs": 12, "nsecs": 500_000_000}}
    assert m.clock_to_s(m.clock_message(12.5, ros2=True)) == 12.5
    found = m.found_from_message(m.found_message("tv", 8.0, Pose2D(1.0, 2.0, 0.5)))
    assert found == m.FoundReport("tv", 8.0, Pose2D(1.0, 2.0, 0.5))
    status = m.status_from_message(m.status_message(True, "all_found", ["tv", "sofa"]))
    assert status == m.StatusReport(True, "all_found", ("tv", "sofa"))


@pytest.mark.parametrize(("call", "message"), [
    (lambda: m.image_to_rgb(image("yuv422", 1, 1, 2, b"\0\0")), "encoding 'yuv422'"),
    (lambda: m.image_to_rgb(image("rgb8", 2, 2, 6, bytes(11))), "11 bytes, but step 6 x height 2 = 12"),
    (lambda: m.image_to_rgb(image("rgb8", 2, 1, 5, bytes(5))), "5 bytes per row"),
    (lambda: m.image_to_depth_m(image("rgb8", 1, 1, 3, bytes(3))), "a depth image must be one of"),
    (lambda: m.image_to_depth_m({**image("16UC1", 1, 1, 2, bytes(2)), "data": "%%%"}), "not base64"),
    (lambda: m.image_to_rgb({"height": 1, "width": 1, "step": 3, "is_bigendian": 0, "data": ""}, "/camera/rgb"),
     "/camera/rgb: missing field 'encoding'"),
    (lambda: m.odometry_pose_twist({"header": {"stamp": {"secs": 1, "nsecs": 0}}}, "/odom"),
     "missing field 'pose'"),
    (lambda: m.odometry_pose_twist(m.odometry_message(0.0, Pose2D(0, 0, 0), 0, 0) | {"header": {"stamp": 5}}),
     "expected a time"),
    (lambda: m.camera_info_to_intrinsics({"height": 1, "width": 1, "K": [0.0] * 9}), "is the camera calibrated"),
    (lambda: m.camera_info_to_intrinsics({"height": 1, "width": 1, "K": [1.0] * 4}), "expected 9 numbers"),
    (lambda: m.camera_info_to_intrinsics({"height": 1, "width": 1, "K": [10**400] + [1.0] * 8}), "K[0]: not a"),
    (lambda: m.twist_to_command({"linear": {"x": "fast"}, "angular": {"z": 0}}, "/cmd"), "/cmd: linear.x"),
    (lambda: m.bumper_state({"bumper": 5, "state": 1}), "bumper 5"),
    (lambda: m.transforms_in({"transforms": [{"header": {"frame_id": "a"}, "child_frame_id": "b",
                                             "transform": {"translation": {"x": 0, "y": 0, "z": 0},
                                                           "rotation": {"x": 0, "y": 0, "z": 0, "w": 0}}}]}),
     "zero quaternion"),
    (lambda: m.stamp_to_s({"secs": 1, "nsecs": 2_000_000_000}), "outside"),
    (lambda: m.found_from_message({"data": "not json"}), "not JSON"),
])
def test_malformed_messages_raise_a_finder_error(call: object, message: str) -> None:
    with pytest.raises(FinderError, match=message.replace("(", r"\(").replace("[", r"\[")):
        call()  # type: ignore[operator]
