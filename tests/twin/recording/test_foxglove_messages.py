"""Conversions to Foxglove messages: hand-computed layouts, quaternions, depth encodings, JSON."""

import dataclasses
import math

import numpy as np
import pytest

pytest.importorskip("foxglove_schemas_protobuf")

from finder.geometry import R_BODY_OPTICAL, rpy_to_matrix
from finder.mapping.grid import GridSpec
from twin.recording import foxglove_messages as fm
from twin.recording.json_channel import to_jsonable
from twin.recording.mcap_writer import topic_safe


def _matrix_from_quaternion(x: float, y: float, z: float, w: float) -> np.ndarray:
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def test_quaternions_reproduce_their_rotations_on_every_branch() -> None:
    rng = np.random.default_rng(3)
    rotations = [np.eye(3), R_BODY_OPTICAL, rpy_to_matrix(math.pi, 0, 0), rpy_to_matrix(0, math.pi, 0)]
    rotations += [rpy_to_matrix(0, 0, math.pi)]
    rotations += [rpy_to_matrix(*rng.uniform(-math.pi, math.pi, 3)) for _ in range(20)]
    for R in rotations:
        q = fm.quaternion_from_matrix(R)
        assert q[3] >= 0.0
        assert math.isclose(sum(v * v for v in q), 1.0, rel_tol=1e-12)
        np.testing.assert_allclose(_matrix_from_quaternion(*q), R, atol=1e-12)


def test_optical_mount_quaternion_is_the_ros_one() -> None:
    # rpy (-pi/2, 0, -pi/2): the well-known optical-frame quaternion (-0.5, 0.5, -0.5, 0.5).
    np.testing.assert_allclose(fm.quaternion_from_matrix(R_BODY_OPTICAL), (-0.5, 0.5, -0.5, 0.5), atol=1e-12)


def test_yaw_pose_quaternion() -> None:
    from finder.types import Pose2D

    pose = fm.pose_from_pose2d(Pose2D(1.0, -2.0, math.pi / 2), z_m=0.3)
    assert (pose.position.x, pose.position.y, pose.position.z) == (1.0, -2.0, 0.3)
    assert math.isclose(pose.orientation.z, math.sqrt(0.5)) and math.isclose(pose.orientation.w, math.sqrt(0.5))


def test_stamps_are_integer_nanoseconds() -> None:
    assert fm.stamp_ns(1.5) == 1_500_000_000
    assert fm.stamp_ns(0.1) == 100_000_000
    ts = fm.timestamp(fm.stamp_ns(2.25))
    assert (ts.seconds, ts.nanos) == (2, 250_000_000)
    with pytest.raises(ValueError):
        fm.stamp_ns(-1.0)


def test_grid_cells_are_y_major_with_interleaved_fields() -> None:
    spec = GridSpec(origin_x_m=-1.0, origin_y_m=2.0, resolution_m=0.5, height_cells=2, width_cells=3)
    a = np.arange(6, dtype=np.float32).reshape(2, 3)
    b = -np.arange(6, dtype=np.int8).reshape(2, 3)
    g = fm.grid(7, "odom", spec, [("a", a), ("b", b)])
    assert g.column_count == 3 and g.cell_stride == 5 and g.row_stride == 15
    assert [(f.name, f.offset) for f in g.fields] == [("a", 0), ("b", 4)]
    assert (g.pose.position.x, g.pose.position.y, g.cell_size.x) == (-1.0, 2.0, 0.5)
    # Cell (row 1 = second row along +y, col 2) starts at byte 1 * row_stride + 2 * cell_stride.
    start = 1 * g.row_stride + 2 * g.cell_stride
    assert np.frombuffer(g.data[start : start + 4], "<f4")[0] == 5.0
    assert np.frombuffer(g.data[start + 4 : start + 5], np.int8)[0] == -5
    assert len(g.data) == 2 * g.row_stride


def test_grid_rejects_a_layer_of_the_wrong_shape() -> None:
    spec = GridSpec(0.0, 0.0, 1.0, 2, 2)
    with pytest.raises(ValueError, match="shape"):
        fm.grid(0, "odom", spec, [("v", np.zeros((3, 2), np.float32))])


def test_depth_16uc1_is_millimetres_and_32fc1_is_metres() -> None:
    depth = np.array([[0.0, 0.4004], [3.9996, 70.0]], dtype=np.float32)
    mm = fm.raw_depth(0, "cam", depth, "16UC1")
    assert (mm.width, mm.height, mm.step, mm.encoding) == (2, 2, 4, "16UC1")
    np.testing.assert_array_equal(np.frombuffer(mm.data, "<u2").reshape(2, 2), [[0, 400], [4000, 65535]])
    m = fm.raw_depth(0, "cam", depth, "32FC1")
    np.testing.assert_array_equal(np.frombuffer(m.data, "<f4").reshape(2, 2), depth)
    with pytest.raises(ValueError):
        fm.raw_depth(0, "cam", depth, "mono8")


def test_calibration_has_k_and_p() -> None:
    from finder.types import CameraIntrinsics

    intr = CameraIntrinsics(640, 480, 500.0, 510.0, 319.5, 239.5)
    cal = fm.calibration(0, "camera_rgb_optical_frame", intr)
    assert list(cal.K) == [500.0, 0.0, 319.5, 0.0, 510.0, 239.5, 0.0, 0.0, 1.0]
    assert list(cal.P) == [500.0, 0.0, 319.5, 0.0, 0.0, 510.0, 239.5, 0.0, 0.0, 0.0, 1.0, 0.0]
    assert (cal.width, cal.height, cal.frame_id) == (640, 480, "camera_rgb_optical_frame")


def test_semantic_layers_take_the_argmax_above_the_threshold() -> None:
    evidence = np.zeros((2, 1, 3), np.float32)
    evidence[0, 0] = [0.5, 0.05, 0.2]
    evidence[1, 0] = [0.1, 0.0, 0.7]
    label, rgba, best = fm.semantic_layers(evidence, min_evidence=0.1)
    np.testing.assert_array_equal(label[0], [0, -1, 1])
    np.testing.assert_array_equal(rgba[0, :, 3], [255, 0, 255])
    np.testing.assert_allclose(best[0], [0.5, 0.05, 0.7])
    assert len({tuple(c) for c in fm.label_palette(8)}) == 8


def test_json_conversion_is_strict() -> None:
    @dataclasses.dataclass(frozen=True)
    class Row:
        found: tuple[str, ...]
        mspl: float | None

    out = to_jsonable({"row": Row(("tv",), float("nan")), "n": np.int64(3), "v": np.array([1.5, np.inf])})
    assert out == {"row": {"found": ["tv"], "mspl": None}, "n": 3, "v": [1.5, None]}


def test_topic_safe_names() -> None:
    assert topic_safe("potted plant") == "potted_plant"
    assert topic_safe(" tv/monitor ") == "tv_monitor"
    assert topic_safe("///") == "unnamed"


def test_palette_of_no_labels_is_empty() -> None:
    from twin.recording.foxglove_messages import label_palette

    assert label_palette(0).shape == (0, 3)
