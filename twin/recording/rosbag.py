"""Export an MCAP recording to a rosbag2 (``rosbags``; no ROS install needed) for robot-side tools.

The MCAP file stays the one source of truth; this converts what ROS has standard messages for:

==========================  ==============================  ==================================
MCAP topic                  rosbag2 topic                   ROS 2 type
==========================  ==============================  ==================================
/camera/rgb/compressed      /camera/rgb/image_raw/compressed sensor_msgs/msg/CompressedImage
/camera/depth               /camera/depth/image_raw          sensor_msgs/msg/Image (same encoding)
/camera/calibration         /camera/rgb/camera_info          sensor_msgs/msg/CameraInfo
/tf                         /tf                              tf2_msgs/msg/TFMessage
/map/occupancy              /map                             nav_msgs/msg/OccupancyGrid
/metrics                    /metrics                         std_msgs/msg/String (the JSON text)
==========================  ==============================  ==================================

Float score maps, Foxglove scene updates and image annotations have no standard ROS message and
are left out (``export_rosbag2`` returns what it skipped). The bag is rosbag2 format version 9
(SQLite3 storage), the one ROS 2 Jazzy writes.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from rosbags.rosbag2 import Writer
from rosbags.typesys import Stores, get_typestore

from twin.recording.mcap_reader import read_messages

Convert = Callable[[Any, Any], Any]  # (typestore, decoded MCAP message) -> ROS message


@dataclass(frozen=True)
class RosbagExport:
    topics: dict[str, str] = field(default_factory=dict)  # rosbag2 topic -> ROS type
    counts: dict[str, int] = field(default_factory=dict)  # rosbag2 topic -> messages
    skipped: tuple[str, ...] = ()  # MCAP topics without a ROS equivalent


def _time(ts: Any, stamp: Any) -> Any:
    return ts.types["builtin_interfaces/msg/Time"](sec=int(stamp.seconds), nanosec=int(stamp.nanos))


def _header(ts: Any, stamp: Any, frame_id: str) -> Any:
    return ts.types["std_msgs/msg/Header"](stamp=_time(ts, stamp), frame_id=frame_id)


def _u8(data: bytes) -> np.ndarray:
    return np.frombuffer(data, dtype=np.uint8).copy()


def _compressed(ts: Any, m: Any) -> Any:
    return ts.types["sensor_msgs/msg/CompressedImage"](
        header=_header(ts, m.timestamp, m.frame_id), format=m.format, data=_u8(m.data)
    )


def _image(ts: Any, m: Any) -> Any:
    return ts.types["sensor_msgs/msg/Image"](
        header=_header(ts, m.timestamp, m.frame_id),
        height=m.height,
        width=m.width,
        encoding=m.encoding,
        is_bigendian=0,
        step=m.step,
        data=_u8(m.data),
    )


def _camera_info(ts: Any, m: Any) -> Any:
    roi = ts.types["sensor_msgs/msg/RegionOfInterest"](x_offset=0, y_offset=0, height=0, width=0, do_rectify=False)
    return ts.types["sensor_msgs/msg/CameraInfo"](
        header=_header(ts, m.timestamp, m.frame_id),
        height=m.height,
        width=m.width,
        distortion_model=m.distortion_model,
        d=np.array(m.D, dtype=np.float64),
        k=np.array(m.K, dtype=np.float64),
        r=np.array(m.R, dtype=np.float64),
        p=np.array(m.P, dtype=np.float64),
        binning_x=0,
        binning_y=0,
        roi=roi,
    )


def _vector3(ts: Any, v: Any) -> Any:
    return ts.types["geometry_msgs/msg/Vector3"](x=v.x, y=v.y, z=v.z)


def _quaternion(ts: Any, q: Any) -> Any:
    return ts.types["geometry_msgs/msg/Quaternion"](x=q.x, y=q.y, z=q.z, w=q.w)


def _tf(ts: Any, m: Any) -> Any:
    stamped = [
        ts.types["geometry_msgs/msg/TransformStamped"](
            header=_header(ts, t.timestamp, t.parent_frame_id),
            child_frame_id=t.child_frame_id,
            transform=ts.types["geometry_msgs/msg/Transform"](
                translation=_vector3(ts, t.translation), rotation=_quaternion(ts, t.rotation)
            ),
        )
        for t in m.transforms
    ]
    return ts.types["tf2_msgs/msg/TFMessage"](transforms=stamped)


def _occupancy(ts: Any, m: Any) -> Any:
    if len(m.fields) != 1 or m.cell_stride != 1 or m.cell_size.x != m.cell_size.y:
        raise ValueError("an occupancy Grid must have one int8 field and square cells")
    position = ts.types["geometry_msgs/msg/Point"](x=m.pose.position.x, y=m.pose.position.y, z=m.pose.position.z)
    origin = ts.types["geometry_msgs/msg/Pose"](position=position, orientation=_quaternion(ts, m.pose.orientation))
    info = ts.types["nav_msgs/msg/MapMetaData"](
        map_load_time=_time(ts, m.timestamp),
        resolution=m.cell_size.x,
        width=m.column_count,
        height=len(m.data) // m.row_stride,
        origin=origin,
    )
    return ts.types["nav_msgs/msg/OccupancyGrid"](
        header=_header(ts, m.timestamp, m.frame_id), info=info, data=np.frombuffer(m.data, dtype=np.int8).copy()
    )


def _string(ts: Any, value: Any) -> Any:
    return ts.types["std_msgs/msg/String"](data=json.dumps(value, sort_keys=True))


# MCAP topic -> (rosbag2 topic, ROS type, converter)
ROUTES: dict[str, tuple[str, str, Convert]] = {
    "/camera/rgb/compressed": ("/camera/rgb/image_raw/compressed", "sensor_msgs/msg/CompressedImage", _compressed),
    "/camera/depth": ("/camera/depth/image_raw", "sensor_msgs/msg/Image", _image),
    "/camera/calibration": ("/camera/rgb/camera_info", "sensor_msgs/msg/CameraInfo", _camera_info),
    "/tf": ("/tf", "tf2_msgs/msg/TFMessage", _tf),
    "/map/occupancy": ("/map", "nav_msgs/msg/OccupancyGrid", _occupancy),
    "/metrics": ("/metrics", "std_msgs/msg/String", _string),
}


def export_rosbag2(mcap_path: str | Path, bag_dir: str | Path, store: Stores = Stores.ROS2_JAZZY) -> RosbagExport:
    """Write ``bag_dir`` (must not exist) from the recording at ``mcap_path``."""
    ts = get_typestore(store)
    topics: dict[str, str] = {}
    counts: dict[str, int] = {}
    skipped: set[str] = set()
    connections: dict[str, Any] = {}
    with Writer(Path(bag_dir), version=9) as writer:
        for msg in read_messages(mcap_path):
            route = ROUTES.get(msg.topic)
            if route is None:
                skipped.add(msg.topic)
                continue
            topic, msgtype, convert = route
            conn = connections.get(topic)
            if conn is None:
                conn = writer.add_connection(topic, msgtype, typestore=ts)
                connections[topic] = conn
                topics[topic] = msgtype
            writer.write(conn, msg.log_time_ns, ts.serialize_cdr(convert(ts, msg.value), msgtype))
            counts[topic] = counts.get(topic, 0) + 1
    return RosbagExport(topics, counts, tuple(sorted(skipped)))
