"""Pure conversions from this project's typed messages to Foxglove protobuf schemas.

No file I/O here: every function returns one protobuf message, so each is unit-testable on its
own. Stamps are simulated time in integer nanoseconds. Grids keep the project's layout (row 0 at
the minimum-y edge, rows along +y, columns along +x), which is exactly ``foxglove.Grid``'s
row-major, y-major order with the pose at the corner of cell (0, 0).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import cv2
import numpy as np
from foxglove_schemas_protobuf.CameraCalibration_pb2 import CameraCalibration
from foxglove_schemas_protobuf.Color_pb2 import Color
from foxglove_schemas_protobuf.CompressedImage_pb2 import CompressedImage
from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
from foxglove_schemas_protobuf.Grid_pb2 import Grid
from foxglove_schemas_protobuf.PackedElementField_pb2 import PackedElementField
from foxglove_schemas_protobuf.Pose_pb2 import Pose
from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
from foxglove_schemas_protobuf.RawImage_pb2 import RawImage
from foxglove_schemas_protobuf.Vector2_pb2 import Vector2
from foxglove_schemas_protobuf.Vector3_pb2 import Vector3
from google.protobuf.timestamp_pb2 import Timestamp
from numpy.typing import NDArray

from finder.geometry import FloatArray
from finder.mapping.grid import GridSpec, OccupancyGrid
from finder.types import CameraIntrinsics, Pose2D

NS_PER_S = 1_000_000_000
DEPTH_ENCODINGS = ("16UC1", "32FC1")


def stamp_ns(stamp_s: float) -> int:
    """Simulated seconds -> integer nanoseconds (rounded; negative times are rejected)."""
    if not (stamp_s >= 0.0 and math.isfinite(stamp_s)):
        raise ValueError(f"stamps must be finite and >= 0 s, got {stamp_s}")
    return round(stamp_s * NS_PER_S)


def timestamp(t_ns: int) -> Timestamp:
    return Timestamp(seconds=t_ns // NS_PER_S, nanos=t_ns % NS_PER_S)


def quaternion_from_matrix(R: FloatArray) -> tuple[float, float, float, float]:
    """A rotation matrix -> unit quaternion (x, y, z, w), w >= 0 (Shepperd's branch choice)."""
    m = np.asarray(R, dtype=np.float64)[:3, :3]
    tr = float(np.trace(m))
    diag = (tr, float(m[0, 0]), float(m[1, 1]), float(m[2, 2]))
    k = int(np.argmax(diag))
    if k == 0:
        s = 2.0 * math.sqrt(1.0 + tr)
        q = ((m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, s / 4.0)
    elif k == 1:
        s = 2.0 * math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = (s / 4.0, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s)
    elif k == 2:
        s = 2.0 * math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = ((m[0, 1] + m[1, 0]) / s, s / 4.0, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s)
    else:
        s = 2.0 * math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = ((m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, s / 4.0, (m[1, 0] - m[0, 1]) / s)
    x, y, z, w = (float(v) for v in q)
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    sign = -1.0 if w < 0.0 else 1.0
    return (sign * x / norm, sign * y / norm, sign * z / norm, sign * w / norm)


def pose_from_matrix(T: FloatArray) -> Pose:
    x, y, z, w = quaternion_from_matrix(T[:3, :3])
    t = T[:3, 3]
    return Pose(
        position=Vector3(x=float(t[0]), y=float(t[1]), z=float(t[2])), orientation=Quaternion(x=x, y=y, z=z, w=w)
    )


def pose_from_pose2d(pose: Pose2D, z_m: float = 0.0) -> Pose:
    half = pose.yaw_rad / 2.0
    return Pose(
        position=Vector3(x=pose.x_m, y=pose.y_m, z=z_m),
        orientation=Quaternion(x=0.0, y=0.0, z=math.sin(half), w=math.cos(half)),
    )


def frame_transform(t_ns: int, parent: str, child: str, T_parent_child: FloatArray) -> FrameTransform:
    pose = pose_from_matrix(T_parent_child)
    return FrameTransform(
        timestamp=timestamp(t_ns),
        parent_frame_id=parent,
        child_frame_id=child,
        translation=pose.position,
        rotation=pose.orientation,
    )


def color(r: float, g: float, b: float, a: float = 1.0) -> Color:
    return Color(r=r, g=g, b=b, a=a)


# -- images --------------------------------------------------------------------------------------
def compressed_rgb(t_ns: int, frame_id: str, rgb: NDArray[np.uint8], jpeg_quality: int = 90) -> CompressedImage:
    """An (H, W, 3) RGB image -> JPEG (cv2 encodes BGR, so the channels are swapped first)."""
    if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.dtype != np.uint8:
        raise ValueError(f"expected an (H, W, 3) uint8 RGB image, got {rgb.shape} {rgb.dtype}")
    ok, buf = cv2.imencode(".jpg", cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, jpeg_quality])
    if not ok:
        raise ValueError("cv2.imencode failed to encode the RGB image as JPEG")
    return CompressedImage(timestamp=timestamp(t_ns), frame_id=frame_id, data=buf.tobytes(), format="jpeg")


def raw_depth(t_ns: int, frame_id: str, depth_m: NDArray[np.float32], encoding: str = "16UC1") -> RawImage:
    """Depth in metres -> ``16UC1`` (millimetres, 0 = invalid, saturating at 65.535 m) or ``32FC1`` (metres)."""
    if depth_m.ndim != 2:
        raise ValueError(f"expected an (H, W) depth image, got {depth_m.shape}")
    h, w = depth_m.shape
    if encoding == "16UC1":
        mm = np.clip(np.rint(np.nan_to_num(depth_m, nan=0.0) * 1000.0), 0, np.iinfo(np.uint16).max)
        data = np.ascontiguousarray(mm.astype("<u2")).tobytes()
        step = 2 * w
    elif encoding == "32FC1":
        data = np.ascontiguousarray(depth_m.astype("<f4")).tobytes()
        step = 4 * w
    else:
        raise ValueError(f"depth encoding must be one of {DEPTH_ENCODINGS}, got {encoding!r}")
    return RawImage(
        timestamp=timestamp(t_ns), frame_id=frame_id, width=w, height=h, encoding=encoding, step=step, data=data
    )


def rgb_image(t_ns: int, frame_id: str, rgb: NDArray[np.uint8]) -> RawImage:
    h, w = rgb.shape[:2]
    return RawImage(
        timestamp=timestamp(t_ns),
        frame_id=frame_id,
        width=w,
        height=h,
        encoding="rgb8",
        step=3 * w,
        data=np.ascontiguousarray(rgb, dtype=np.uint8).tobytes(),
    )


def calibration(t_ns: int, frame_id: str, intrinsics: CameraIntrinsics) -> CameraCalibration:
    """Pinhole calibration without distortion: K, identity R and P = [K | 0]."""
    K = intrinsics.K
    P = np.hstack([K, np.zeros((3, 1))])
    return CameraCalibration(
        timestamp=timestamp(t_ns),
        frame_id=frame_id,
        width=intrinsics.width_px,
        height=intrinsics.height_px,
        distortion_model="plumb_bob",
        D=[0.0] * 5,
        K=[float(v) for v in K.ravel()],
        R=[float(v) for v in np.eye(3).ravel()],
        P=[float(v) for v in P.ravel()],
    )


# -- grids ---------------------------------------------------------------------------------------
_NUMERIC = {
    np.dtype(np.uint8): PackedElementField.UINT8,
    np.dtype(np.int8): PackedElementField.INT8,
    np.dtype(np.uint16): PackedElementField.UINT16,
    np.dtype(np.int16): PackedElementField.INT16,
    np.dtype(np.float32): PackedElementField.FLOAT32,
    np.dtype(np.float64): PackedElementField.FLOAT64,
}


def grid(t_ns: int, frame_id: str, spec: GridSpec, layers: Sequence[tuple[str, NDArray[np.generic]]]) -> Grid:
    """Interleave the named (H, W) layers cell by cell into one ``foxglove.Grid``."""
    if not layers:
        raise ValueError("a grid needs at least one layer")
    dtypes = [np.dtype(a.dtype).newbyteorder("<") for _, a in layers]
    fields: list[PackedElementField] = []
    offset = 0
    for (name, array), dt in zip(layers, dtypes, strict=True):
        if array.shape != spec.shape:
            raise ValueError(f"layer {name!r} has shape {array.shape}, grid is {spec.shape}")
        numeric = _NUMERIC.get(np.dtype(array.dtype))
        if numeric is None:
            raise ValueError(f"layer {name!r}: unsupported dtype {array.dtype}")
        fields.append(PackedElementField(name=name, offset=offset, type=numeric))
        offset += dt.itemsize
    record = np.dtype([(name, dt) for (name, _), dt in zip(layers, dtypes, strict=True)])
    cells = np.empty(spec.shape, dtype=record)
    for name, array in layers:
        cells[name] = array
    return Grid(
        timestamp=timestamp(t_ns),
        frame_id=frame_id,
        pose=pose_from_pose2d(Pose2D(spec.origin_x_m, spec.origin_y_m, 0.0)),
        column_count=spec.width_cells,
        cell_size=Vector2(x=spec.resolution_m, y=spec.resolution_m),
        row_stride=offset * spec.width_cells,
        cell_stride=offset,
        fields=fields,
        data=cells.tobytes(),
    )


def occupancy_grid(t_ns: int, frame_id: str, occupancy: OccupancyGrid) -> Grid:
    """int8 ``occupancy`` field with ``nav_msgs/OccupancyGrid`` meaning (-1 unknown, 0..100)."""
    return grid(t_ns, frame_id, occupancy.spec, [("occupancy", occupancy.data)])


def value_grid(t_ns: int, frame_id: str, spec: GridSpec, values: NDArray[np.floating], name: str = "value") -> Grid:
    return grid(t_ns, frame_id, spec, [(name, np.asarray(values, dtype=np.float32))])


def label_palette(n: int) -> NDArray[np.uint8]:
    """``n`` distinct opaque colours (golden-angle hues), one per label index; deterministic."""
    if n == 0:  # nothing seen yet
        return np.zeros((0, 3), dtype=np.uint8)
    hues = (np.arange(n) * 137.508) % 360.0 / 2.0  # OpenCV hue range is [0, 180)
    hsv = np.stack([hues, np.full(n, 200.0), np.full(n, 230.0)], axis=-1).astype(np.uint8).reshape(1, n, 3)
    return np.asarray(cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB).reshape(n, 3), dtype=np.uint8)


def semantic_layers(
    evidence: NDArray[np.float32], min_evidence: float
) -> tuple[NDArray[np.int16], NDArray[np.uint8], NDArray[np.float32]]:
    """(L, H, W) evidence -> argmax label index (-1 where the best is below ``min_evidence``), RGBA, best value."""
    if evidence.shape[0] == 0:
        h, w = evidence.shape[1:]
        return np.full((h, w), -1, np.int16), np.zeros((h, w, 4), np.uint8), np.zeros((h, w), np.float32)
    best = evidence.max(axis=0).astype(np.float32)
    label = np.where(best >= min_evidence, evidence.argmax(axis=0), -1).astype(np.int16)
    palette = label_palette(evidence.shape[0])
    rgba = np.zeros((*label.shape, 4), dtype=np.uint8)
    known = label >= 0
    rgba[known, :3] = palette[label[known]]
    rgba[known, 3] = 255
    return label, rgba, best


def semantic_grid(
    t_ns: int, frame_id: str, spec: GridSpec, evidence: NDArray[np.float32], min_evidence: float = 0.1
) -> Grid:
    """Argmax label as a Grid with ``label`` (int16, -1 none), ``evidence`` and red/green/blue/alpha fields."""
    label, rgba, best = semantic_layers(evidence, min_evidence)
    layers: list[tuple[str, NDArray[np.generic]]] = [("label", label), ("evidence", best)]
    layers += [(name, rgba[..., i]) for i, name in enumerate(("red", "green", "blue", "alpha"))]
    return grid(t_ns, frame_id, spec, layers)
