"""A short synthetic episode recorded to MCAP and read back channel by channel."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("mcap")
pytest.importorskip("mcap_protobuf")
pytest.importorskip("foxglove_schemas_protobuf")

import cv2
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

from finder.mapping.grid import GridSpec, OccupancyGrid
from finder.mapping.maps import FinderMaps
from finder.perception.text_embedders import HashingEmbedder
from finder.types import Pose2D, RgbdFrame
from tests.finder.mapping.scenes import KINECT_160, Box, camera_pose, observe, room_with_corridor
from twin.recording.mcap_reader import channel_summaries, read_messages
from twin.recording.mcap_writer import McapRecorder, RecorderConfig, RecordingClosedError

SPEC = GridSpec.centered(12.0, 12.0)
TARGETS = ("tv", "potted plant")
STEPS = 3
CAMERA_HEIGHT_M = 0.3


def _gradient_rgb(h: int, w: int) -> np.ndarray:
    v, u = np.mgrid[0:h, 0:w]
    return np.stack([u * 255 // (w - 1), v * 255 // (h - 1), np.full_like(u, 128)], -1).astype(np.uint8)


def _step_inputs(k: int) -> tuple[float, RgbdFrame, list, Pose2D]:
    yaw = k * math.pi / 3
    boxes = [*room_with_corridor(), Box(1.0, 1.6, -0.3, 0.3, 0.0, 0.5, "couch")]
    frame, dets = observe(boxes, camera_pose(0.0, 0.0, yaw, CAMERA_HEIGHT_M), KINECT_160)
    stamp = 0.5 * k
    frame = dataclasses.replace(frame, stamp_s=stamp, rgb=_gradient_rgb(KINECT_160.height_px, KINECT_160.width_px))
    return stamp, frame, dets, Pose2D(0.0, 0.0, yaw)


def _record_episode(path: Path, config: RecorderConfig | None = None) -> FinderMaps:
    maps = FinderMaps(SPEC, HashingEmbedder(), TARGETS)
    with McapRecorder(path, config, metadata={"world_seed": "0"}) as rec:
        for k in range(STEPS):
            stamp, frame, dets, odom = _step_inputs(k)
            maps.update(frame, dets, {"tv": 0.2 * k, "potted plant": 0.1})
            frontiers = maps.frontiers(odom)
            truth = Pose2D(0.01 * k, 0.0, odom.yaw_rad)
            path_xy = [[0.0, 0.0], [0.5, 0.2 * k], [1.0, 0.0]]
            rec.record_step(stamp, frame, odom, dets, maps, None, frontiers, path_xy, truth, 0 if frontiers else None)
        rec.record_metrics({"success": True, "mspl": float("nan"), "found": ("tv",), "steps": np.int64(STEPS)})
    return maps


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, FinderMaps]:
    path = tmp_path_factory.mktemp("rec") / "episode.mcap"
    return path, _record_episode(path)


def test_every_channel_has_its_topic_schema_and_count(recording: tuple[Path, FinderMaps]) -> None:
    path, _ = recording
    expected = {
        "/camera/rgb/compressed": ("foxglove.CompressedImage", STEPS),
        "/camera/depth": ("foxglove.RawImage", STEPS),
        "/camera/calibration": ("foxglove.CameraCalibration", STEPS),
        "/detections": ("foxglove.ImageAnnotations", STEPS),
        "/tf": ("foxglove.FrameTransforms", STEPS),
        "/map/occupancy": ("foxglove.Grid", STEPS),
        "/map/unified": ("foxglove.Grid", STEPS),
        "/map/score/tv": ("foxglove.Grid", STEPS),
        "/map/score/potted_plant": ("foxglove.Grid", STEPS),
        "/map/semantic": ("foxglove.Grid", STEPS),
        "/map/semantic/labels": ("finder.SemanticLegend", STEPS),
        "/plan/path": ("foxglove.SceneUpdate", STEPS),
        "/frontiers": ("foxglove.SceneUpdate", STEPS),
        "/metrics": ("finder.EpisodeRow", 1),
    }
    got = {t: (c.schema_name, c.message_count) for t, c in channel_summaries(path).items()}
    assert got == expected
    # The same through the plain mcap reader, counting the messages themselves.
    counts: dict[str, int] = {}
    with path.open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, channel, _ in reader.iter_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
        assert reader.get_header().library.startswith("finder-twin")
        assert any(m.name == "episode" for m in reader.iter_metadata())
    assert counts == {t: n for t, (_, n) in expected.items()}


def test_protobuf_decoder_reads_the_grids(recording: tuple[Path, FinderMaps]) -> None:
    path, maps = recording
    with path.open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        grids = [m.decoded_message for m in reader.iter_decoded_messages(topics=["/map/occupancy"])]
    last = grids[-1]
    window = maps.occupancy.explored_window()
    assert window is not None
    assert last.frame_id == "odom" and last.column_count == window.cols
    assert [(f.name, f.type) for f in last.fields] == [("occupancy", 2)]  # INT8
    data = np.frombuffer(last.data, np.int8).reshape(-1, last.column_count)
    rows, cols = slice(window.row0, window.row0 + window.rows), slice(window.col0, window.col0 + window.cols)
    np.testing.assert_array_equal(data, maps.occupancy_grid().data[rows, cols])
    corner = SPEC.subgrid(window.row0, window.col0, 1, 1)
    assert math.isclose(last.pose.position.x, corner.origin_x_m)
    assert math.isclose(last.pose.position.y, corner.origin_y_m)
    assert math.isclose(last.cell_size.x, SPEC.resolution_m)
    assert {-1, 0, 100} & set(np.unique(data).tolist())


def test_score_and_unified_grids_hold_the_final_maps(recording: tuple[Path, FinderMaps]) -> None:
    path, maps = recording
    window = maps.occupancy.explored_window()
    assert window is not None
    rows, cols = slice(window.row0, window.row0 + window.rows), slice(window.col0, window.col0 + window.cols)
    last = {m.topic: m.value for m in read_messages(path, ["/map/unified", "/map/score/tv", "/map/semantic"])}
    tv = np.frombuffer(last["/map/score/tv"].data, "<f4").reshape(window.rows, window.cols)
    np.testing.assert_allclose(tv, maps.scene.values[0, rows, cols])
    assert tv.max() > 0.0
    unified = np.frombuffer(last["/map/unified"].data, "<f4").reshape(window.rows, window.cols)
    np.testing.assert_allclose(unified, maps.unified()[rows, cols])
    semantic = last["/map/semantic"]
    assert [f.name for f in semantic.fields] == ["label", "evidence", "red", "green", "blue", "alpha"]
    assert semantic.cell_stride == 2 + 4 + 4
    cells = np.frombuffer(semantic.data, np.dtype([("label", "<i2"), ("evidence", "<f4"), ("rgba", "u1", 4)]))
    assert "couch" in maps.semantic.labels
    assert (cells["label"] == maps.semantic.labels.index("couch")).any()


def test_images_decode_to_what_was_recorded(recording: tuple[Path, FinderMaps]) -> None:
    path, _ = recording
    _, frame, dets, _ = _step_inputs(STEPS - 1)
    msgs = list(read_messages(path, ["/camera/rgb/compressed", "/camera/depth", "/detections"]))
    jpeg = [m for m in msgs if m.topic == "/camera/rgb/compressed"][-1]
    assert jpeg.value.format == "jpeg" and jpeg.log_time_ns == round(frame.stamp_s * 1e9)
    bgr = cv2.imdecode(np.frombuffer(jpeg.value.data, np.uint8), cv2.IMREAD_COLOR)
    assert bgr is not None
    rgb = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
    assert np.abs(rgb.astype(int) - frame.rgb.astype(int)).mean() < 3.0  # JPEG, not lossless
    depth = [m for m in msgs if m.topic == "/camera/depth"][-1].value
    assert (depth.encoding, depth.width, depth.height) == ("16UC1", KINECT_160.width_px, KINECT_160.height_px)
    mm = np.frombuffer(depth.data, "<u2").reshape(depth.height, depth.width)
    np.testing.assert_array_equal(mm, np.rint(frame.depth_m * 1000.0).astype(np.uint16))
    annotations = [m for m in msgs if m.topic == "/detections"][-1].value
    assert len(annotations.points) == len(dets) == len(annotations.texts)
    if dets:
        u0, v0, u1, v1 = dets[0].box_xyxy_px
        assert [(p.x, p.y) for p in annotations.points[0].points] == [(u0, v0), (u1, v0), (u1, v1), (u0, v1)]
        assert annotations.texts[0].text.startswith(dets[0].label)


def test_tf_tree_and_markers(recording: tuple[Path, FinderMaps]) -> None:
    path, _ = recording
    msgs = list(read_messages(path, ["/tf", "/frontiers", "/plan/path", "/metrics"]))
    tf = [m.value for m in msgs if m.topic == "/tf"][-1]
    edges = {(t.parent_frame_id, t.child_frame_id): t for t in tf.transforms}
    assert set(edges) == {
        ("map", "odom"),
        ("odom", "base_footprint"),
        ("base_footprint", "camera_rgb_optical_frame"),
        ("map", "ground_truth/base_footprint"),
    }
    mount = edges[("base_footprint", "camera_rgb_optical_frame")]
    assert math.isclose(mount.translation.z, CAMERA_HEIGHT_M, abs_tol=1e-9)
    assert math.isclose(mount.translation.x, 0.0, abs_tol=1e-9)
    np.testing.assert_allclose(
        [mount.rotation.x, mount.rotation.y, mount.rotation.z, mount.rotation.w], [-0.5, 0.5, -0.5, 0.5], atol=1e-9
    )
    odom = edges[("odom", "base_footprint")]
    assert math.isclose(odom.rotation.z, math.sin((STEPS - 1) * math.pi / 6), abs_tol=1e-9)
    assert math.isclose(edges[("map", "ground_truth/base_footprint")].translation.x, 0.01 * (STEPS - 1))
    path_update = [m.value for m in msgs if m.topic == "/plan/path"][-1]
    assert path_update.entities[0].frame_id == "odom"
    assert len(path_update.entities[0].lines[0].points) == 3
    frontiers = [m.value for m in msgs if m.topic == "/frontiers"][-1].entities[0]
    assert len(frontiers.spheres) == len(frontiers.texts) > 0
    float(frontiers.texts[0].text)  # the value, as text
    metrics = [m.value for m in msgs if m.topic == "/metrics"]
    assert metrics == [{"success": True, "mspl": None, "found": ["tv"], "steps": STEPS}]


def test_messages_are_in_simulated_time(recording: tuple[Path, FinderMaps]) -> None:
    path, _ = recording
    times = sorted({m.log_time_ns for m in read_messages(path)})
    assert times == [round(0.5 * k * 1e9) for k in range(STEPS)]


def test_close_is_idempotent_and_nothing_is_written_after_it(tmp_path: Path) -> None:
    path = tmp_path / "closed.mcap"
    rec = McapRecorder(path)
    _, frame, _, odom = _step_inputs(0)
    rec.record_step(0.0, frame, odom)
    rec.close()
    rec.close()
    size = path.stat().st_size
    with pytest.raises(RecordingClosedError):
        rec.record_step(0.5, frame, odom)
    with pytest.raises(RecordingClosedError):
        rec.record_metrics({"success": False})
    assert rec.closed and path.stat().st_size == size
    assert channel_summaries(path)["/tf"].message_count == 1


def test_an_exception_mid_episode_still_leaves_a_readable_file(tmp_path: Path) -> None:
    path = tmp_path / "crash.mcap"
    occupancy = OccupancyGrid(SPEC, np.full(SPEC.shape, -1, np.int8))
    with pytest.raises(RuntimeError, match="boom"), McapRecorder(path) as rec:
        for k in range(2):
            stamp, frame, dets, odom = _step_inputs(k)
            rec.record_step(stamp, frame, odom, dets, occupancy=occupancy)
        raise RuntimeError("boom")
    summary = channel_summaries(path)
    assert summary["/camera/depth"].message_count == 2
    assert summary["/map/occupancy"].message_count == 2
    assert "/frontiers" not in summary and "/metrics" not in summary


def test_options_thin_the_maps_and_switch_the_depth_encoding(tmp_path: Path) -> None:
    path = tmp_path / "thin.mcap"
    config = RecorderConfig(
        depth_encoding="32FC1", maps_every_n_steps=2, crop_maps_to_explored=False, compression="lz4"
    )
    _record_episode(path, config)
    summary = channel_summaries(path)
    assert summary["/map/unified"].message_count == 2  # steps 0 and 2 of 3
    assert summary["/camera/depth"].message_count == STEPS
    depth = [m.value for m in read_messages(path, ["/camera/depth"])][-1]
    assert depth.encoding == "32FC1" and depth.step == 4 * depth.width
    grid = [m.value for m in read_messages(path, ["/map/occupancy"])][-1]
    assert grid.column_count == SPEC.width_cells and len(grid.data) == SPEC.width_cells * SPEC.height_cells


def test_recording_does_not_need_pybullet() -> None:
    import subprocess
    import sys

    code = "import sys, twin.recording; assert 'pybullet' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)


def test_a_killed_recording_is_recovered_up_to_the_last_flushed_chunk(tmp_path: Path) -> None:
    import shutil

    from twin.recording.mcap_reader import recover_recording

    live, cut, fixed = tmp_path / "live.mcap", tmp_path / "cut.mcap", tmp_path / "fixed.mcap"
    rec = McapRecorder(live, RecorderConfig(chunk_size_bytes=4096))
    for k in range(4):
        stamp, frame, dets, odom = _step_inputs(k)
        rec.record_step(stamp, frame, odom, dets)
    shutil.copy(live, cut)  # what a SIGKILL would leave: no summary, no footer
    rec.close()
    with pytest.raises(ValueError, match="summary"):
        channel_summaries(cut)
    saved = recover_recording(cut, fixed)
    summary = channel_summaries(fixed)
    assert saved == sum(c.message_count for c in summary.values()) > 0
    assert summary["/camera/depth"].schema_name == "foxglove.RawImage"
    assert summary["/tf"].message_count >= 3  # a 4 kB chunk holds less than one step
    assert sum(1 for _ in read_messages(fixed)) == saved
