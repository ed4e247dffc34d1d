"""ROS 2 messages (rclpy's generated classes) <-> the plain dicts :mod:`finder.ros.messages` reads and writes.

Both doors speak the same dicts: rosbridge's JSON decodes to them, and over DDS this module turns an
rclpy message into one and back, field by field from the class's own type description
(``SLOT_TYPES``). So the conversions between messages and the method's observations (odometry,
images, camera info, tf, the clock, the reports) are written once, in :mod:`finder.ros.messages`,
and shared by both transports.

Byte arrays (``uint8[]``, such as ``Image.data``) become ``bytes``; a dict may hold them as bytes, a
list of ints, or base64 text (rosbridge's encoding of them), and all three are accepted. Fixed-size
numeric arrays (``float64[36]``) become lists. A dict that does not fit the class (a missing nested
message, a string for a number) is a :class:`RosMessageError` naming the type and the field.
"""

from __future__ import annotations

import base64
import binascii
import importlib
from collections.abc import Mapping
from typing import Any

from finder.errors import FinderError
from finder.ros.fields import RosMessageError

BYTE_TYPES = ("uint8", "octet", "byte", "char")
FLOAT_TYPES = ("float", "double", "long double")
INT_BITS = {"int8": 8, "int16": 16, "int32": 32, "int64": 64, "uint8": 8, "uint16": 16, "uint32": 32, "uint64": 64,
            "byte": 8, "octet": 8, "char": 8}


def ros2_message_class(type_name: str) -> Any:
    """The rclpy class of a ROS 2 type name (``sensor_msgs/msg/Image``), or a FinderError naming the package."""
    parts = type_name.split("/")
    if len(parts) != 3 or parts[1] != "msg" or not all(parts):
        raise RosMessageError(f"a ROS 2 message type is package/msg/Name, got {type_name!r}")
    package, _, name = parts
    try:
        module = importlib.import_module(f"{package}.msg")
    except ImportError as error:
        raise FinderError(f"the ROS 2 message package {package!r} is not installed ({error}); `make install` "
                          "installs the project's ros2 extra and builds the interface packages that have no "
                          "wheel (tf2_msgs, kobuki_ros_interfaces)") from None
    cls = getattr(module, name, None)
    if cls is None or not hasattr(cls, "SLOT_TYPES"):
        raise RosMessageError(f"the ROS 2 package {package!r} has no message {name!r}")
    return cls


def type_name_of(cls: Any) -> str:
    """``package/msg/Name`` of an rclpy message class (what the ROS 2 graph reports for its topics)."""
    package = cls.__module__.split(".")[0]
    return f"{package}/msg/{cls.__name__}"


def _namespaced_class(slot: Any) -> Any:
    return ros2_message_class("/".join([*slot.namespaces, slot.name]))


def _is_message(slot: Any) -> bool:
    return hasattr(slot, "namespaces") and hasattr(slot, "name")


def _element_type(slot: Any) -> Any | None:
    """The element type of an array or sequence slot, None for a scalar."""
    return getattr(slot, "value_type", None)


def _bytes_of(value: Any, where: str) -> bytes:
    if isinstance(value, bytes | bytearray | memoryview):
        return bytes(value)
    if isinstance(value, str):
        try:
            return base64.b64decode(value, validate=True)
        except (binascii.Error, ValueError) as error:
            raise RosMessageError(f"{where}: not base64 ({error})") from None
    try:
        return bytes(value)
    except (TypeError, ValueError) as error:
        raise RosMessageError(f"{where}: expected bytes, base64 text or a list of byte values ({error})") from None


def _scalar_in(typename: str | None, value: Any, where: str) -> Any:
    """``value`` checked against a basic type (rclpy checks field types only when asked to, at publish time)."""
    if typename in FLOAT_TYPES:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise RosMessageError(f"{where}: expected a number, got {value!r:.60}")
        return float(value)
    if typename in INT_BITS:
        bits, signed = INT_BITS[typename], typename.startswith("int")
        low, high = (-(1 << (bits - 1)), (1 << (bits - 1)) - 1) if signed else (0, (1 << bits) - 1)
        if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
            raise RosMessageError(f"{where}: expected an integer in [{low}, {high}], got {value!r:.60}")
        return value
    if typename == "boolean" and not isinstance(value, bool):
        raise RosMessageError(f"{where}: expected true or false, got {value!r:.60}")
    return value


def _value_in(slot: Any, value: Any, where: str) -> Any:
    if _is_message(slot):
        return dict_to_ros2(_namespaced_class(slot), value, where)
    element = _element_type(slot)
    if element is not None and getattr(element, "typename", None) in BYTE_TYPES:
        value = _bytes_of(value, where)  # before the size check: base64 text is longer than its bytes
    size = getattr(slot, "size", None)  # a fixed-size array's
    if size is not None and hasattr(value, "__len__") and len(value) != size:
        raise RosMessageError(f"{where}: expected {size} values, got {len(value)}")
    if element is None:
        if hasattr(slot, "maximum_size") or type(slot).__name__.endswith("String"):
            if not isinstance(value, str):
                raise RosMessageError(f"{where}: expected a string, got {value!r:.60}")
            return value
        return _scalar_in(getattr(slot, "typename", None), value, where)
    if _is_message(element):
        if not isinstance(value, list | tuple):
            raise RosMessageError(f"{where}: expected a list of messages, got {type(value).__name__}")
        cls = _namespaced_class(element)
        return [dict_to_ros2(cls, item, f"{where}[{i}]") for i, item in enumerate(value)]
    if getattr(element, "typename", None) in BYTE_TYPES:
        return value
    if not isinstance(value, list | tuple):
        raise RosMessageError(f"{where}: expected a list, got {type(value).__name__}")
    return [_scalar_in(getattr(element, "typename", None), item, f"{where}[{i}]") for i, item in enumerate(value)]


def dict_to_ros2(cls: Any, value: Any, where: str = "") -> Any:
    """An instance of the rclpy class ``cls`` holding the fields of ``value`` (fields it omits keep their
    defaults; fields the class does not have are an error)."""
    where = where or type_name_of(cls)
    if not isinstance(value, Mapping):
        raise RosMessageError(f"{where}: expected a mapping for {type_name_of(cls)}, got {type(value).__name__}")
    slots = dict(zip(cls.get_fields_and_field_types(), cls.SLOT_TYPES, strict=True))
    unknown = sorted(set(value) - set(slots))
    if unknown:
        raise RosMessageError(f"{where}: {type_name_of(cls)} has no field {', '.join(map(repr, unknown))}")
    msg = cls()
    for name, item in value.items():
        path = f"{where}.{name}"
        try:
            setattr(msg, name, _value_in(slots[name], item, path))
        except (AssertionError, TypeError, ValueError, OverflowError) as error:
            if isinstance(error, RosMessageError):
                raise
            raise RosMessageError(f"{path}: {item!r:.60} does not fit {type_name_of(cls)} ({error})") from None
    return msg


def _value_out(slot: Any, value: Any) -> Any:
    if _is_message(slot):
        return ros2_to_dict(value)
    element = _element_type(slot)
    if element is None:
        return value
    if _is_message(element):
        return [ros2_to_dict(item) for item in value]
    if getattr(element, "typename", None) in BYTE_TYPES:
        return value.tobytes() if hasattr(value, "tobytes") else bytes(value)
    return value.tolist() if hasattr(value, "tolist") else list(value)


def ros2_to_dict(msg: Any) -> dict[str, Any]:
    """The fields of an rclpy message as a dict of plain values (nested messages as dicts, byte arrays as bytes)."""
    cls = type(msg)
    return {name: _value_out(slot, getattr(msg, name))
            for name, slot in zip(cls.get_fields_and_field_types(), cls.SLOT_TYPES, strict=True)}
