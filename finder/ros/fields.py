"""Reading and writing the common parts of ROS messages as plain dicts: fields, stamps and headers.

A message arrives as a plain ``dict``, decoded from rosbridge's JSON or converted from an rclpy
message (:mod:`finder.ros.ros2_messages`). Reading one goes through
:func:`field` and the typed readers below, so a malformed message (a missing field, a string where
a number belongs) is one :class:`RosMessageError` naming the topic and the field's dotted path,
never a bare ``KeyError``. ROS 1 and ROS 2 differ in their stamps (``{secs, nsecs}`` against
``{sec, nanosec}``) and headers (ROS 2 has no ``seq``); both are read, either is written.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from finder.errors import FinderError
from finder.numbers import finite_number

NS_PER_S = 1_000_000_000


class RosMessageError(FinderError, ValueError):
    """A ROS message that cannot be read: the message names the topic (when known) and the field."""


def where(topic: str, path: str) -> str:
    """How an error names a field: ``/odom: pose.pose.position.x`` (or just the path without a topic)."""
    return f"{topic}: {path}" if topic else path


def field(msg: Any, path: str, topic: str = "") -> Any:
    """The value at a dotted ``path`` of a message (``"header.stamp"``), or a RosMessageError naming it."""
    value = msg
    walked: list[str] = []
    for key in path.split("."):
        if not isinstance(value, Mapping):
            name = ".".join(walked) or "the message"
            raise RosMessageError(f"malformed message on {where(topic, name)}: expected a mapping holding "
                                  f"{key!r}, got {type(value).__name__}")
        walked.append(key)
        if key not in value:
            raise RosMessageError(f"malformed message on {topic or 'a topic'}: missing field {'.'.join(walked)!r}")
        value = value[key]
    return value


def number(msg: Any, path: str, topic: str = "") -> float:
    """A finite number at ``path`` (ints and floats; booleans are refused)."""
    value = field(msg, path, topic)
    read = finite_number(value)
    if read is None:
        raise RosMessageError(f"malformed message on {where(topic, path)}: expected a finite number, got {value!r}")
    return read


def integer(msg: Any, path: str, topic: str = "", minimum: int | None = None) -> int:
    """An integer at ``path`` (optionally at least ``minimum``)."""
    value = field(msg, path, topic)
    if isinstance(value, bool) or not isinstance(value, int):
        raise RosMessageError(f"malformed message on {where(topic, path)}: expected an integer, got {value!r}")
    if minimum is not None and value < minimum:
        raise RosMessageError(f"malformed message on {where(topic, path)}: {value} is below {minimum}")
    return value


def text(msg: Any, path: str, topic: str = "") -> str:
    value = field(msg, path, topic)
    if not isinstance(value, str):
        raise RosMessageError(f"malformed message on {where(topic, path)}: expected a string, got {value!r}")
    return value


def stamp_to_s(stamp: Any, topic: str = "", path: str = "header.stamp") -> float:
    """Seconds of a ROS 1 ``{secs, nsecs}`` or ROS 2 ``{sec, nanosec}`` time."""
    if isinstance(stamp, Mapping) and "secs" in stamp:
        secs, nsecs = integer(stamp, "secs", topic), integer(stamp, "nsecs", topic)
    elif isinstance(stamp, Mapping) and "sec" in stamp:
        secs, nsecs = integer(stamp, "sec", topic), integer(stamp, "nanosec", topic)
    else:
        raise RosMessageError(f"malformed message on {where(topic, path)}: expected a time {{secs, nsecs}} or "
                              f"{{sec, nanosec}}, got {stamp!r}")
    if not 0 <= nsecs < NS_PER_S:
        raise RosMessageError(f"malformed message on {where(topic, path)}: nanoseconds {nsecs} outside [0, 1e9)")
    return secs + nsecs / NS_PER_S


def stamp_from_s(t_s: float, ros2: bool = False) -> dict[str, int]:
    """The ROS time of ``t_s`` seconds, rounded to the nanosecond (ROS 2 field names with ``ros2``)."""
    if not math.isfinite(t_s):
        raise RosMessageError(f"cannot stamp a message at {t_s} s")
    total_ns = round(t_s * NS_PER_S)
    secs, nsecs = divmod(total_ns, NS_PER_S)
    return {"sec": secs, "nanosec": nsecs} if ros2 else {"secs": secs, "nsecs": nsecs}


def header(stamp_s: float, frame_id: str, ros2: bool = False) -> dict[str, Any]:
    """A std_msgs/Header (ROS 1 carries a ``seq``, always 0 here: ROS fills it in)."""
    if ros2:
        return {"stamp": stamp_from_s(stamp_s, ros2=True), "frame_id": frame_id}
    return {"seq": 0, "stamp": stamp_from_s(stamp_s), "frame_id": frame_id}


def header_stamp_s(msg: Any, topic: str = "") -> float:
    """The ``header.stamp`` of a stamped message, in seconds."""
    return stamp_to_s(field(msg, "header.stamp", topic), topic)


def frame_id(msg: Any, topic: str = "", path: str = "header.frame_id") -> str:
    """A frame id without the leading ``/`` ROS 1 tf allowed (tf2 names frames without it)."""
    return text(msg, path, topic).lstrip("/")
