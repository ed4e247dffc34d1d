"""``finder run``: its errors in one sentence, and a short run against a fake lockstep robot."""

from __future__ import annotations

import json
import math
import socket
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("roslibpy")
pytest.importorskip("websockets")

from finder.geometry import FloatArray
from finder.ros import messages as m
from finder.ros.buffers import turtlebot2_camera_mount
from finder.ros.topics import RosTopics
from finder.types import CameraIntrinsics, Pose2D
from tests.finder.ros.fake_rosbridge import FakeRosbridge
from twin.cli import main

TOPICS = RosTopics()
CONFIG = "perception: {text_embedder: hashing, detector: ssd}\n"


def closed_url() -> str:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return f"ws://127.0.0.1:{s.getsockname()[1]}"


def error_of(argv: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("finder: error: ") and "\n" not in err
    return err


def test_an_unknown_target_is_one_clear_error(capsys: pytest.CaptureFixture[str]) -> None:
    err = error_of(["run", "--robot", "ws://127.0.0.1:9", "--targets", "tv", "unicorn"], capsys)
    assert "unknown object category 'unicorn'" in err


def test_the_ground_truth_camera_does_not_cross_the_door(capsys: pytest.CaptureFixture[str]) -> None:
    err = error_of(["run", "--robot", "ws://127.0.0.1:9", "--targets", "tv", "--detector", "perfect"], capsys)
    assert "ground-truth camera" in err and "--detector ssd" in err


def test_a_bad_address_is_refused(capsys: pytest.CaptureFixture[str]) -> None:
    assert "ws://HOST:PORT" in error_of(["run", "--robot", "http://robot:9090", "--targets", "tv"], capsys)


def test_an_unreachable_robot_names_its_url(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("cv2")
    config = tmp_path / "c.yaml"
    config.write_text(CONFIG)
    url = closed_url()
    err = error_of(["run", "--robot", url, "--targets", "tv", "--config", str(config), "--connect-timeout", "0.5"],
                   capsys)
    assert f"no rosbridge answered at {url}" in err


class FakeLockstepTwin:
    """A robot in an empty room that steps 0.1 s per velocity message, then publishes odometry, a frame
    (a grey wall 2 m ahead) and the clock; its state is latched (sent to every new subscriber)."""

    def __init__(self) -> None:
        self.t_s, self.pose, self.v, self.w = 0.0, Pose2D(0.0, 0.0, 0.0), 0.0, 0.0
        self.intrinsics = CameraIntrinsics.from_fov(64, 48, math.radians(57.0), math.radians(43.0))
        self.server = FakeRosbridge(self.on_publish, self.on_subscribe)

    def publish_state(self) -> None:
        import numpy as np

        s, t = self.server, self.t_s
        s.publish(TOPICS.odometry, m.odometry_message(t, self.pose, self.v, self.w))
        s.publish(TOPICS.camera_info, m.intrinsics_to_camera_info(self.intrinsics, t, TOPICS.camera_frame))
        s.publish(TOPICS.depth, m.depth_to_image(np.full((48, 64), 2.0), t, TOPICS.camera_frame))
        s.publish(TOPICS.rgb, m.rgb_to_image(np.full((48, 64, 3), 128, np.uint8), t, TOPICS.camera_frame))
        s.publish(TOPICS.clock, m.clock_message(t))

    def on_subscribe(self, server: FakeRosbridge, topic: str) -> None:
        if topic == TOPICS.tf_static:
            mount: FloatArray = turtlebot2_camera_mount()
            server.publish(topic, m.tf_message([m.transform_stamped(0.0, "base_footprint", TOPICS.camera_frame,
                                                                    mount)]))
        if topic == TOPICS.clock:  # the client's last subscription
            self.publish_state()

    def on_publish(self, server: FakeRosbridge, topic: str, msg: dict[str, Any]) -> None:
        if topic != TOPICS.velocity:
            return
        command = m.twist_to_command(msg)
        self.v, self.w = command.linear_mps, command.angular_radps
        self.pose = self.pose.compose(Pose2D(self.v * 0.1, 0.0, self.w * 0.1))
        self.t_s = round(self.t_s + 0.1, 9)
        self.publish_state()


def test_a_short_run_on_a_lockstep_robot(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("cv2")
    config = tmp_path / "c.yaml"
    config.write_text(CONFIG)
    twin = FakeLockstepTwin()
    try:
        code = main(["run", "--robot", twin.server.url, "--targets", "tv", "sofa", "--config", str(config), "--steps",
                     "3", "--lockstep", "--map-bounds", "-5", "-5", "5", "5", "--out", str(tmp_path)])
        assert code == 0, capsys.readouterr().err
        assert twin.server.wait_for(lambda: bool(twin.server.published(TOPICS.status)))
        assert twin.server.wait_for(lambda: len(twin.server.published(TOPICS.velocity)) == 13)  # close's zero too
        statuses = twin.server.published(TOPICS.status)
        velocities = twin.server.published(TOPICS.velocity)
    finally:
        twin.server.stop()
    run = json.loads((tmp_path / "run.json").read_text())
    assert (run["targets"], run["found"], run["stop_reason"]) == (["tv", "sofa"], [], "budget")
    assert (run["decision_steps"], run["sim_time_s"], run["lockstep"]) == (3, pytest.approx(1.2), True)
    assert [s["stamp_s"] for s in run["steps"]] == pytest.approx([0.4, 0.8, 1.2])  # 4 control ticks per decision
    assert all(s["linear_mps"] == 0.0 and s["angular_radps"] == pytest.approx(1.0) for s in run["steps"])  # look around
    assert run["steps"][-1]["yaw_rad"] == pytest.approx(1.2, abs=1e-6)  # 12 ticks of 0.1 rad
    assert m.status_from_message(statuses[-1]) == m.StatusReport(True, "budget", (), decision_steps=3, method="finder")
    assert len(velocities) == 13 and m.twist_to_command(velocities[-1]).angular_radps == 0.0  # 12 ticks, then close
    assert "found 0/2" in capsys.readouterr().out


def test_the_door_file_and_flags_set_the_topics_the_episode_sets_the_drive(tmp_path: Path) -> None:
    from twin.cli import build_parser
    from twin.commands.run import robot_config, run_config

    door = tmp_path / "door.yaml"
    door.write_text("topics: {bumper: /bumper, ros2: false}\nwatchdog_s: 0.4\ncontrol_period_s: 0.5\n")
    args = build_parser().parse_args(["run", "--robot", "ws://10.0.0.7:9090", "--targets", "tv", "--door", str(door),
                                      "--velocity-topic", "/cmd_vel_mux/input/navi", "--ros2"])
    config = run_config(args)
    robot = robot_config(config, args)
    assert (robot.url, robot.topics.bumper, robot.topics.velocity) == ("ws://10.0.0.7:9090", "/bumper",
                                                                       "/cmd_vel_mux/input/navi")
    assert robot.topics.ros2 and robot.topics.message_type("odometry") == "nav_msgs/msg/Odometry"
    assert robot.watchdog_s == 0.4  # the file's
    assert robot.control_period_s == config.robot.sim.control_dt_s  # the method's own, not the file's
    assert robot.limits == config.robot.turtlebot.limits


def test_a_door_file_with_an_unknown_key_is_one_clear_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                                            ) -> None:
    door = tmp_path / "door.yaml"
    door.write_text("topics: {velocty: /x}\n")
    err = error_of(["run", "--robot", closed_url(), "--targets", "tv", "--door", str(door)], capsys)
    assert "unknown config key 'topics.velocty'" in err


def test_the_weights_alone_choose_yolo_for_the_robot(tmp_path: Path) -> None:
    pytest.importorskip("onnxruntime")
    import numpy as np

    from tests.finder.perception.tiny_onnx import constant_head_model
    from twin.cli import build_parser
    from twin.commands.run import run_config

    weights = tmp_path / "yolo.onnx"
    weights.write_bytes(constant_head_model(np.zeros((1, 84, 1), dtype=np.float32)))
    args = build_parser().parse_args(["run", "--robot", "ws://10.0.0.7:9090", "--targets", "tv",
                                      "--detector-weights", str(weights)])
    perception = run_config(args).perception
    assert (perception.detector, perception.yolo_weights) == ("yolo", str(weights.absolute()))
