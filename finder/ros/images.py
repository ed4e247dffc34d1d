"""sensor_msgs/Image and sensor_msgs/CameraInfo <-> numpy arrays and :class:`CameraIntrinsics`.

rosbridge sends a ``uint8[]`` field (``Image.data``) as a base64 string in JSON; a list of byte
values is read too. Rows may be padded: row ``r`` starts at byte ``r * step``. Colour images of
encodings rgb8, bgr8, rgba8, bgra8 and mono8 become (H, W, 3) uint8 RGB. Depth follows REP 118 and
the Kinect driver: ``16UC1`` (or ``mono16``) in millimetres with 0 = no return, ``32FC1`` in metres
with NaN/inf for no return; either becomes (H, W) float32 metres with invalid pixels 0.0 (the
:class:`finder.types.RgbdFrame` convention). Multi-byte pixels honour ``is_bigendian``.
"""

from __future__ import annotations

import base64
import binascii
from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import NDArray

from finder.numbers import finite_number
from finder.ros.fields import RosMessageError, field, header, integer, text, where
from finder.types import CameraIntrinsics

# colour encoding -> (channels, the indices of R, G and B among them)
_COLOUR: Mapping[str, tuple[int, tuple[int, ...]]] = MappingProxyType({
    "rgb8": (3, (0, 1, 2)),
    "bgr8": (3, (2, 1, 0)),
    "rgba8": (4, (0, 1, 2)),
    "bgra8": (4, (2, 1, 0)),
    "mono8": (1, (0, 0, 0)),
})
# depth encoding -> (numpy dtype of a pixel, units per metre)
_DEPTH: Mapping[str, tuple[str, float]] = MappingProxyType(
    {"16UC1": ("u2", 1000.0), "mono16": ("u2", 1000.0), "32FC1": ("f4", 1.0)}
)
MAX_DEPTH_MM = 65535


def _data_bytes(msg: Any, topic: str) -> bytes:
    data = field(msg, "data", topic)
    if isinstance(data, str):
        try:
            return base64.b64decode(data, validate=True)
        except (binascii.Error, ValueError) as error:
            raise RosMessageError(f"malformed image on {where(topic, 'data')}: not base64 ({error})") from error
    if isinstance(data, bytes | bytearray):
        return bytes(data)
    if isinstance(data, list):
        try:
            return bytes(data)
        except (TypeError, ValueError) as error:
            raise RosMessageError(f"malformed image on {where(topic, 'data')}: not a list of bytes") from error
    raise RosMessageError(f"malformed image on {where(topic, 'data')}: expected base64 text or a list of bytes, "
                          f"got {type(data).__name__}")


def _pixels(msg: Any, topic: str, channels: int, dtype: str) -> NDArray[Any]:
    """The (H, W, channels) array of an image, row padding dropped, byte order from ``is_bigendian``."""
    height = integer(msg, "height", topic, minimum=1)
    width = integer(msg, "width", topic, minimum=1)
    step = integer(msg, "step", topic, minimum=1)
    big = bool(integer(msg, "is_bigendian", topic, minimum=0))
    kind = np.dtype(dtype).newbyteorder(">" if big else "<")
    row_bytes = width * channels * kind.itemsize
    if step < row_bytes:
        raise RosMessageError(f"malformed image on {where(topic, 'step')}: {step} bytes per row, but {width} px of "
                              f"{text(msg, 'encoding', topic)} need {row_bytes}")
    data = _data_bytes(msg, topic)
    if len(data) != step * height:
        raise RosMessageError(f"malformed image on {where(topic, 'data')}: {len(data)} bytes, but step {step} x "
                              f"height {height} = {step * height}")
    rows = np.frombuffer(data, dtype=np.uint8).reshape(height, step)[:, :row_bytes]
    return np.ascontiguousarray(rows).view(kind).reshape(height, width, channels)


def image_to_rgb(msg: Any, topic: str = "") -> NDArray[np.uint8]:
    """An (H, W, 3) uint8 RGB array of a colour or mono8 sensor_msgs/Image."""
    encoding = text(msg, "encoding", topic)
    if encoding not in _COLOUR:
        raise RosMessageError(f"image on {topic or 'a topic'} has encoding {encoding!r}; a colour image must be one "
                              f"of {', '.join(_COLOUR)}")
    channels, order = _COLOUR[encoding]
    pixels = _pixels(msg, topic, channels, "u1")
    return np.ascontiguousarray(pixels[:, :, list(order)], dtype=np.uint8)


def image_to_depth_m(msg: Any, topic: str = "") -> NDArray[np.float32]:
    """An (H, W) float32 depth in metres (invalid = 0.0) of a 16UC1 (mm) or 32FC1 (m) sensor_msgs/Image."""
    encoding = text(msg, "encoding", topic)
    if encoding not in _DEPTH:
        raise RosMessageError(f"depth image on {topic or 'a topic'} has encoding {encoding!r}; a depth image must "
                              f"be one of {', '.join(_DEPTH)}")
    dtype, units_per_m = _DEPTH[encoding]
    raw = _pixels(msg, topic, 1, dtype)[:, :, 0]
    with np.errstate(invalid="ignore", over="ignore"):
        depth = (raw.astype(np.float64) / units_per_m).astype(np.float32)
    return np.where(np.isfinite(depth) & (depth > 0.0), depth, np.float32(0.0)).astype(np.float32)


def _encoded(pixels: NDArray[Any]) -> str:
    return base64.b64encode(np.ascontiguousarray(pixels).tobytes()).decode("ascii")


def rgb_to_image(rgb: NDArray[np.uint8], stamp_s: float, frame_id: str, ros2: bool = False) -> dict[str, Any]:
    """A sensor_msgs/Image (rgb8, no row padding, base64 data) of an (H, W, 3) uint8 array."""
    array = np.asarray(rgb)
    if array.ndim != 3 or array.shape[2] != 3 or array.dtype != np.uint8:
        raise RosMessageError(f"an RGB image must be an (H, W, 3) uint8 array, got {array.shape} {array.dtype}")
    height, width = array.shape[:2]
    return {"header": header(stamp_s, frame_id, ros2), "height": height, "width": width, "encoding": "rgb8",
            "is_bigendian": 0, "step": 3 * width, "data": _encoded(array)}


def depth_to_image(
    depth_m: NDArray[np.floating[Any]], stamp_s: float, frame_id: str, encoding: str = "16UC1", ros2: bool = False
) -> dict[str, Any]:
    """A little-endian depth sensor_msgs/Image: ``16UC1`` millimetres (0 = invalid, rounded, at most 65535)
    or ``32FC1`` metres (NaN = invalid); invalid input is any value <= 0 or not finite."""
    array = np.asarray(depth_m, dtype=np.float64)
    if array.ndim != 2:
        raise RosMessageError(f"a depth image must be an (H, W) array, got shape {array.shape}")
    valid = np.isfinite(array) & (array > 0.0)
    if encoding == "16UC1":
        mm = np.clip(np.rint(np.where(valid, array, 0.0) * 1000.0), 0, MAX_DEPTH_MM)
        pixels: NDArray[Any] = mm.astype("<u2")
    elif encoding == "32FC1":
        pixels = np.where(valid, array, np.nan).astype("<f4")
    else:
        raise RosMessageError(f"depth encoding must be 16UC1 or 32FC1, got {encoding!r}")
    height, width = array.shape
    return {"header": header(stamp_s, frame_id, ros2), "height": height, "width": width, "encoding": encoding,
            "is_bigendian": 0, "step": width * pixels.itemsize, "data": _encoded(pixels)}


def camera_info_to_intrinsics(msg: Any, topic: str = "") -> CameraIntrinsics:
    """The pinhole intrinsics of a sensor_msgs/CameraInfo (``K`` in ROS 1, ``k`` in ROS 2, row-major 3x3)."""
    key = "K" if isinstance(msg, Mapping) and "K" in msg else "k"
    K = field(msg, key, topic)
    if not isinstance(K, list | tuple) or len(K) != 9:
        raise RosMessageError(f"malformed camera info on {where(topic, key)}: expected 9 numbers, got {K!r}")
    numbers = {name: _element(K, i, key, topic) for name, i in (("fx", 0), ("cx", 2), ("fy", 4), ("cy", 5))}
    width = integer(msg, "width", topic, minimum=1)
    height = integer(msg, "height", topic, minimum=1)
    if not (numbers["fx"] > 0.0 and numbers["fy"] > 0.0):
        raise RosMessageError(f"camera info on {topic or 'a topic'} has no focal length (K = {list(K)}): is the "
                              "camera calibrated?")
    return CameraIntrinsics(width, height, numbers["fx"], numbers["fy"], numbers["cx"], numbers["cy"])


def _element(values: Any, index: int, key: str, topic: str) -> float:
    value = finite_number(values[index])
    if value is None:
        raise RosMessageError(f"malformed camera info on {where(topic, f'{key}[{index}]')}: not a finite number")
    return value


def intrinsics_to_camera_info(
    intrinsics: CameraIntrinsics, stamp_s: float, frame_id: str, ros2: bool = False
) -> dict[str, Any]:
    """A sensor_msgs/CameraInfo of an undistorted pinhole camera: K, R = I, P = [K | 0], D = 0 (plumb_bob)."""
    K = [float(v) for v in intrinsics.K.ravel()]
    R = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    P = [K[0], K[1], K[2], 0.0, K[3], K[4], K[5], 0.0, K[6], K[7], K[8], 0.0]
    d, k, r, p = ("d", "k", "r", "p") if ros2 else ("D", "K", "R", "P")
    return {
        "header": header(stamp_s, frame_id, ros2), "height": intrinsics.height_px, "width": intrinsics.width_px,
        "distortion_model": "plumb_bob", d: [0.0] * 5, k: K, r: R, p: P, "binning_x": 0, "binning_y": 0,
        "roi": {"x_offset": 0, "y_offset": 0, "height": 0, "width": 0, "do_rectify": False},
    }
