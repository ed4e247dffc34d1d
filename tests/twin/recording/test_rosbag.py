"""The rosbag2 export of a recording, read back with rosbags' own reader."""

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("rosbags")
pytest.importorskip("mcap_protobuf")

from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

from tests.twin.recording.test_mcap_recorder import STEPS, _record_episode
from twin.recording.mcap_reader import read_messages
from twin.recording.rosbag import export_rosbag2


def test_export_reads_back_with_standard_ros_types(tmp_path: Path) -> None:
    mcap_path = tmp_path / "episode.mcap"
    _record_episode(mcap_path)
    result = export_rosbag2(mcap_path, tmp_path / "bag")
    assert result.topics == {
        "/camera/rgb/image_raw/compressed": "sensor_msgs/msg/CompressedImage",
        "/camera/depth/image_raw": "sensor_msgs/msg/Image",
        "/camera/rgb/camera_info": "sensor_msgs/msg/CameraInfo",
        "/tf": "tf2_msgs/msg/TFMessage",
        "/map": "nav_msgs/msg/OccupancyGrid",
        "/metrics": "std_msgs/msg/String",
    }
    assert "/frontiers" in result.skipped and "/map/unified" in result.skipped

    ts = get_typestore(Stores.ROS2_JAZZY)
    decoded: dict[str, list] = {}
    with Reader(tmp_path / "bag") as reader:
        assert {c.topic: c.msgtype for c in reader.connections} == result.topics
        for conn, _, raw in reader.messages():
            decoded.setdefault(conn.topic, []).append(ts.deserialize_cdr(raw, conn.msgtype))
    assert {t: len(v) for t, v in decoded.items()} == {**dict.fromkeys(result.topics, STEPS), "/metrics": 1}

    grid = [m.value for m in read_messages(mcap_path, ["/map/occupancy"])][-1]
    occ = decoded["/map"][-1]
    assert (occ.info.width, occ.info.height) == (grid.column_count, len(grid.data) // grid.row_stride)
    assert occ.info.origin.position.x == pytest.approx(grid.pose.position.x)
    np.testing.assert_array_equal(occ.data, np.frombuffer(grid.data, np.int8))
    assert occ.header.frame_id == "odom"

    depth = [m.value for m in read_messages(mcap_path, ["/camera/depth"])][-1]
    image = decoded["/camera/depth/image_raw"][-1]
    assert (image.encoding, image.width, image.height) == ("16UC1", depth.width, depth.height)
    assert image.data.tobytes() == depth.data
    frames = {(t.header.frame_id, t.child_frame_id) for t in decoded["/tf"][-1].transforms}
    assert ("base_footprint", "camera_rgb_optical_frame") in frames
    assert decoded["/camera/rgb/camera_info"][-1].k[0] > 0.0
