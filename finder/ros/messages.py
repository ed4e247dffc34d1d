"""Conversions between rosbridge's JSON messages (plain dicts) and :mod:`finder.types`, both directions.

The method's side (:class:`finder.ros.robot.RosRobot`) decodes odometry, bumper events,
images, camera info, tf and the clock and encodes velocity commands; a server in front of the twin
uses the other direction. Nothing here talks to a network. Readers take the ``topic`` a message came
from, to name it in a :class:`RosMessageError` (a FinderError) when a field is missing or wrong.
Writers take ``ros2=True`` for ROS 2 stamps and headers. Images and camera info live in
:mod:`finder.ros.images` and are re-exported here.

Bumper bearings: the Kobuki's three bumpers (kobuki_msgs/BumperEvent LEFT 0, CENTER 1, RIGHT 2)
are read as +60, 0 and -60 degrees in the robot frame, the bearings the twin reports
(:class:`finder.types.OdometryReading`); a bearing within 30 degrees of straight ahead is CENTER.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from finder.geometry import FloatArray, make_transform
from finder.ros.fields import (
    RosMessageError,
    field,
    frame_id,
    header,
    header_stamp_s,
    integer,
    number,
    stamp_from_s,
    stamp_to_s,
    text,
    where,
)
from finder.ros.images import (
    camera_info_to_intrinsics,
    depth_to_image,
    image_to_depth_m,
    image_to_rgb,
    intrinsics_to_camera_info,
    rgb_to_image,
)
from finder.types import Pose2D, VelocityCommand

__all__ = [
    "BUMPER_CENTER_HALF_WIDTH_RAD", "BUMPER_SIDE_BEARING_RAD", "CENTER", "LEFT", "PRESSED", "RELEASED", "RIGHT",
    "FoundReport", "RosMessageError", "StatusReport", "bumper_bearing_rad", "bumper_event", "bumper_from_bearing",
    "bumper_state", "camera_info_to_intrinsics", "clock_message", "clock_to_s", "depth_to_image", "found_from_message",
    "found_message", "header", "image_to_depth_m", "image_to_rgb", "intrinsics_to_camera_info", "odometry_message",
    "odometry_pose_twist", "rgb_to_image", "stamp_from_s", "stamp_to_s", "status_from_message", "status_message",
    "tf_message", "transform_from_msg", "transform_stamped", "transforms_in", "twist_message", "twist_to_command",
]

LEFT, CENTER, RIGHT = 0, 1, 2  # kobuki_msgs/BumperEvent.bumper
RELEASED, PRESSED = 0, 1  # kobuki_msgs/BumperEvent.state
BUMPER_SIDE_BEARING_RAD = math.radians(60.0)
BUMPER_CENTER_HALF_WIDTH_RAD = math.radians(30.0)


# -- odometry and velocity -------------------------------------------------------------------------------
def _vector(x: float, y: float, z: float) -> dict[str, float]:
    return {"x": float(x), "y": float(y), "z": float(z)}


def yaw_from_quaternion(x: float, y: float, z: float, w: float) -> float:
    """The heading (rotation about z) of a quaternion, not necessarily normalised."""
    if x * x + y * y + z * z + w * w < 1e-12:
        raise RosMessageError("a zero quaternion holds no orientation")
    return math.atan2(2.0 * (w * z + x * y), w * w + x * x - y * y - z * z)


def odometry_pose_twist(msg: Any, topic: str = "") -> tuple[float, Pose2D, float, float]:
    """(stamp_s, pose in the odom frame, forward speed, yaw rate) of a nav_msgs/Odometry."""
    stamp_s = header_stamp_s(msg, topic)
    q = [number(msg, f"pose.pose.orientation.{k}", topic) for k in "xyzw"]
    try:
        yaw = yaw_from_quaternion(*q)
    except RosMessageError as error:
        raise RosMessageError(f"malformed odometry on {where(topic, 'pose.pose.orientation')}: {error}") from None
    pose = Pose2D(number(msg, "pose.pose.position.x", topic), number(msg, "pose.pose.position.y", topic), yaw)
    return stamp_s, pose, number(msg, "twist.twist.linear.x", topic), number(msg, "twist.twist.angular.z", topic)


def odometry_message(
    stamp_s: float, pose: Pose2D, linear_mps: float, angular_radps: float, frame_id: str = "odom",
    child_frame_id: str = "base_footprint", ros2: bool = False,
) -> dict[str, Any]:
    """A nav_msgs/Odometry of a planar pose and body twist (zero covariances)."""
    half = pose.yaw_rad / 2.0
    orientation = {"x": 0.0, "y": 0.0, "z": math.sin(half), "w": math.cos(half)}
    return {
        "header": header(stamp_s, frame_id, ros2), "child_frame_id": child_frame_id,
        "pose": {"pose": {"position": _vector(pose.x_m, pose.y_m, 0.0), "orientation": orientation},
                 "covariance": [0.0] * 36},
        "twist": {"twist": {"linear": _vector(linear_mps, 0.0, 0.0), "angular": _vector(0.0, 0.0, angular_radps)},
                  "covariance": [0.0] * 36},
    }


def twist_message(command: VelocityCommand) -> dict[str, Any]:
    """A geometry_msgs/Twist of a body velocity command."""
    return {"linear": _vector(command.linear_mps, 0.0, 0.0), "angular": _vector(0.0, 0.0, command.angular_radps)}


def twist_to_command(msg: Any, topic: str = "") -> VelocityCommand:
    """The forward speed and yaw rate of a geometry_msgs/Twist (the other components are ignored)."""
    return VelocityCommand(number(msg, "linear.x", topic), number(msg, "angular.z", topic))


# -- bumper -------------------------------------------------------------------------------------------------
def bumper_event(bumper: int, state: int) -> dict[str, int]:
    """A kobuki_msgs/BumperEvent."""
    if bumper not in (LEFT, CENTER, RIGHT) or state not in (RELEASED, PRESSED):
        raise RosMessageError(f"a bumper event needs bumper 0-2 and state 0-1, got bumper {bumper}, state {state}")
    return {"bumper": bumper, "state": state}


def bumper_state(msg: Any, topic: str = "") -> tuple[int, int]:
    """(bumper, state) of a kobuki_msgs/BumperEvent."""
    bumper, state = integer(msg, "bumper", topic), integer(msg, "state", topic)
    if bumper not in (LEFT, CENTER, RIGHT) or state not in (RELEASED, PRESSED):
        raise RosMessageError(f"malformed bumper event on {topic or 'a topic'}: bumper {bumper} (0-2), "
                              f"state {state} (0-1)")
    return bumper, state


def bumper_bearing_rad(bumper: int) -> float:
    """Where a Kobuki bumper is, in the robot frame: LEFT +60 deg, CENTER 0, RIGHT -60 deg."""
    bearings = {LEFT: BUMPER_SIDE_BEARING_RAD, CENTER: 0.0, RIGHT: -BUMPER_SIDE_BEARING_RAD}
    if bumper not in bearings:
        raise RosMessageError(f"unknown Kobuki bumper {bumper} (LEFT 0, CENTER 1, RIGHT 2)")
    return bearings[bumper]


def bumper_from_bearing(bearing_rad: float) -> int:
    """The bumper that feels a contact at ``bearing_rad``: CENTER within +-30 deg, else LEFT (+) or RIGHT (-)."""
    bearing = math.remainder(bearing_rad, 2.0 * math.pi)
    if abs(bearing) <= BUMPER_CENTER_HALF_WIDTH_RAD:
        return CENTER
    return LEFT if bearing > 0.0 else RIGHT


# -- tf and clock -------------------------------------------------------------------------------------------
def _quaternion_from_matrix(R: FloatArray) -> tuple[float, float, float, float]:
    """A rotation matrix -> unit quaternion (x, y, z, w) with w >= 0, from the largest of the four
    squared components (numerically safe for every rotation)."""
    m = np.asarray(R, dtype=np.float64)
    squares = (1.0 + m[0, 0] - m[1, 1] - m[2, 2], 1.0 - m[0, 0] + m[1, 1] - m[2, 2],
               1.0 - m[0, 0] - m[1, 1] + m[2, 2], 1.0 + m[0, 0] + m[1, 1] + m[2, 2])
    i = int(np.argmax(squares))
    s = 0.5 / math.sqrt(max(squares[i], 1e-300))  # 1 / (4 q_i)
    if i == 0:
        q = (0.25 / s, (m[0, 1] + m[1, 0]) * s, (m[0, 2] + m[2, 0]) * s, (m[2, 1] - m[1, 2]) * s)
    elif i == 1:
        q = ((m[0, 1] + m[1, 0]) * s, 0.25 / s, (m[1, 2] + m[2, 1]) * s, (m[0, 2] - m[2, 0]) * s)
    elif i == 2:
        q = ((m[0, 2] + m[2, 0]) * s, (m[1, 2] + m[2, 1]) * s, 0.25 / s, (m[1, 0] - m[0, 1]) * s)
    else:
        q = ((m[2, 1] - m[1, 2]) * s, (m[0, 2] - m[2, 0]) * s, (m[1, 0] - m[0, 1]) * s, 0.25 / s)
    norm = math.sqrt(sum(v * v for v in q)) * (-1.0 if q[3] < 0.0 else 1.0)
    x, y, z, w = (float(v) / norm for v in q)
    return x, y, z, w


def _matrix_from_quaternion(x: float, y: float, z: float, w: float) -> FloatArray:
    n = x * x + y * y + z * z + w * w
    if n < 1e-12:
        raise RosMessageError("a zero quaternion holds no rotation")
    s = 2.0 / n
    return np.array([
        [1.0 - s * (y * y + z * z), s * (x * y - z * w), s * (x * z + y * w)],
        [s * (x * y + z * w), 1.0 - s * (x * x + z * z), s * (y * z - x * w)],
        [s * (x * z - y * w), s * (y * z + x * w), 1.0 - s * (x * x + y * y)],
    ])


def transform_stamped(stamp_s: float, parent: str, child: str, T: FloatArray, ros2: bool = False) -> dict[str, Any]:
    """A geometry_msgs/TransformStamped of ``T_parent_child`` (a 4x4 rigid transform)."""
    matrix = np.asarray(T, dtype=np.float64)
    if matrix.shape != (4, 4):
        raise RosMessageError(f"a transform must be a 4x4 matrix, got shape {matrix.shape}")
    x, y, z, w = _quaternion_from_matrix(matrix[:3, :3])
    rotation = {"x": x, "y": y, "z": z, "w": w}
    return {"header": header(stamp_s, parent, ros2), "child_frame_id": child,
            "transform": {"translation": _vector(*matrix[:3, 3]), "rotation": rotation}}


def transform_from_msg(msg: Any, topic: str = "") -> tuple[str, str, FloatArray]:
    """(parent frame, child frame, ``T_parent_child``) of a geometry_msgs/TransformStamped."""
    parent, child = frame_id(msg, topic), frame_id(msg, topic, "child_frame_id")
    t = [number(msg, f"transform.translation.{k}", topic) for k in "xyz"]
    q = [number(msg, f"transform.rotation.{k}", topic) for k in "xyzw"]
    try:
        R = _matrix_from_quaternion(*q)
    except RosMessageError as error:
        raise RosMessageError(f"malformed transform on {where(topic, 'transform.rotation')}: {error}") from None
    return parent, child, make_transform(R, (t[0], t[1], t[2]))


def tf_message(transforms: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """A tf2_msgs/TFMessage of TransformStamped dicts (:func:`transform_stamped`)."""
    return {"transforms": list(transforms)}


def transforms_in(msg: Any, topic: str = "") -> list[tuple[str, str, FloatArray]]:
    """Every (parent, child, ``T_parent_child``) of a tf2_msgs/TFMessage."""
    transforms = field(msg, "transforms", topic)
    if not isinstance(transforms, list):
        raise RosMessageError(f"malformed tf message on {where(topic, 'transforms')}: expected a list")
    return [transform_from_msg(t, topic) for t in transforms]


def clock_message(t_s: float, ros2: bool = False) -> dict[str, Any]:
    """A rosgraph_msgs/Clock."""
    return {"clock": stamp_from_s(t_s, ros2)}


def clock_to_s(msg: Any, topic: str = "") -> float:
    return stamp_to_s(field(msg, "clock", topic), topic, "clock")


# -- what the method reports (std_msgs/String carrying JSON) -----------------------------------------------
@dataclass(frozen=True)
class FoundReport:
    """A target the method declares found: when (robot clock) and where (its odometry pose)."""

    label: str
    stamp_s: float
    pose: Pose2D


@dataclass(frozen=True)
class StatusReport:
    """Whether the method has finished, why, and what it declared found."""

    done: bool
    stop_reason: str | None
    found: tuple[str, ...]
    decision_steps: int | None = None  # how many decisions the method took, when it says
    method: str | None = None  # which method searched, when it says


def _json_of(msg: Any, topic: str) -> dict[str, Any]:
    try:
        value = json.loads(text(msg, "data", topic))
    except json.JSONDecodeError as error:
        raise RosMessageError(f"malformed report on {where(topic, 'data')}: not JSON ({error})") from None
    if not isinstance(value, dict):
        raise RosMessageError(f"malformed report on {where(topic, 'data')}: expected a JSON object")
    return value


def found_message(label: str, stamp_s: float, pose: Pose2D) -> dict[str, str]:
    """The std_msgs/String of a found target: JSON ``{label, stamp_s, x_m, y_m, yaw_rad}``."""
    report = {"label": label, "stamp_s": stamp_s, "x_m": pose.x_m, "y_m": pose.y_m, "yaw_rad": pose.yaw_rad}
    return {"data": json.dumps(report, allow_nan=False)}


def found_from_message(msg: Any, topic: str = "") -> FoundReport:
    value = _json_of(msg, topic)
    pose = Pose2D(number(value, "x_m", topic), number(value, "y_m", topic), number(value, "yaw_rad", topic))
    return FoundReport(text(value, "label", topic), number(value, "stamp_s", topic), pose)


def status_message(done: bool, stop_reason: str | None, found: Sequence[str], decision_steps: int | None = None,
                   method: str | None = None) -> dict[str, str]:
    """The std_msgs/String of the method's status: JSON ``{done, stop_reason, found, decision_steps, method}``."""
    reason = None if stop_reason is None else str(stop_reason)
    return {"data": json.dumps({"done": bool(done), "stop_reason": reason, "found": [str(f) for f in found],
                                "decision_steps": decision_steps, "method": method})}


def status_from_message(msg: Any, topic: str = "") -> StatusReport:
    value = _json_of(msg, topic)
    done, reason, found = field(value, "done", topic), field(value, "stop_reason", topic), field(value, "found", topic)
    if not isinstance(done, bool) or not (reason is None or isinstance(reason, str)) or not (
        isinstance(found, list) and all(isinstance(f, str) for f in found)
    ):
        raise RosMessageError(f"malformed status on {topic or 'a topic'}: expected done (bool), stop_reason "
                              "(string or null) and found (a list of strings)")
    steps = value.get("decision_steps")
    if steps is not None and (isinstance(steps, bool) or not isinstance(steps, int) or steps < 0):
        raise RosMessageError(f"malformed status on {topic or 'a topic'}: decision_steps must be a count or null")
    method = value.get("method")
    if method is not None and not isinstance(method, str):
        raise RosMessageError(f"malformed status on {topic or 'a topic'}: method must be a name or null")
    return StatusReport(done, reason, tuple(found), steps, method)
