"""RosRobot against a small fake rosbridge v2 server (websockets, loopback, a thread per server).

Every wait is bounded: timeouts of a fraction of a second to a few seconds.
"""

from __future__ import annotations

import math
import socket
import threading
import time
from collections.abc import Iterator
from dataclasses import replace
from typing import Any

import numpy as np
import pytest

pytest.importorskip("roslibpy")
pytest.importorskip("websockets")

from finder.geometry import make_transform, rot_z
from finder.ros import messages as m
from finder.ros.buffers import turtlebot2_camera_mount
from finder.ros.robot import RobotConnectionError, RobotTimeoutError, RosRobot
from finder.ros.robot_config import RosRobotConfig
from finder.ros.topics import RosTopics
from finder.types import CameraIntrinsics, Pose2D, VelocityCommand
from tests.finder.ros.fake_rosbridge import FakeRosbridge, eventually

pytestmark = pytest.mark.filterwarnings("ignore:no tf from:RuntimeWarning")  # the default mount, where untested
TOPICS = RosTopics()
INTRINSICS = CameraIntrinsics(4, 3, 4.0, 4.0, 1.5, 1.0)


@pytest.fixture
def server() -> Iterator[FakeRosbridge]:
    fake = FakeRosbridge()
    yield fake
    fake.stop()


def config(url: str, **changes: Any) -> RosRobotConfig:
    base = RosRobotConfig(url=url, connect_timeout_s=3.0, message_timeout_s=1.0, step_timeout_s=1.0,
                          tf_timeout_s=0.0, watchdog_s=None)
    return replace(base, **changes)


def publish_frame(server: FakeRosbridge, stamp_s: float, depth_stamp_s: float | None = None) -> None:
    rgb = np.full((3, 4, 3), 100, dtype=np.uint8)
    depth = np.full((3, 4), 2.0)
    server.publish(TOPICS.camera_info, m.intrinsics_to_camera_info(INTRINSICS, stamp_s, TOPICS.camera_frame))
    server.publish(TOPICS.depth, m.depth_to_image(depth, stamp_s if depth_stamp_s is None else depth_stamp_s,
                                                  TOPICS.camera_frame))
    server.publish(TOPICS.rgb, m.rgb_to_image(rgb, stamp_s, TOPICS.camera_frame))


def publish_odom(server: FakeRosbridge, stamp_s: float, pose: Pose2D) -> None:
    server.publish(TOPICS.odometry, m.odometry_message(stamp_s, pose, 0.0, 0.0))


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def test_connecting_to_a_closed_port_fails_with_the_url() -> None:
    url = f"ws://127.0.0.1:{free_port()}"
    start = time.monotonic()
    with pytest.raises(RobotConnectionError, match=f"no rosbridge answered at {url} within 0.5 s"):
        RosRobot(config(url, connect_timeout_s=0.5))
    assert time.monotonic() - start < 3.0


def test_capture_waits_for_a_frame_then_times_out_naming_the_topic(server: FakeRosbridge) -> None:
    with RosRobot(config(server.url, message_timeout_s=0.5)) as robot:
        server.wait_subscribed(TOPICS.odometry, TOPICS.rgb, TOPICS.depth, TOPICS.camera_info)
        publish_odom(server, 1.0, Pose2D(0.0, 0.0, 0.0))
        server.publish(TOPICS.camera_info, m.intrinsics_to_camera_info(INTRINSICS, 1.0, TOPICS.camera_frame))
        start = time.monotonic()
        with pytest.raises(RobotTimeoutError, match=r"no /camera/rgb/image_raw within 0\.5 s: is the camera driver"):
            robot.capture()
        assert 0.4 < time.monotonic() - start < 2.0
        later = threading.Timer(0.2, publish_frame, (server, 1.0))  # a frame arriving while capture waits
        later.start()
        frame = robot.capture()
        later.join()
        assert frame.stamp_s == 1.0 and frame.rgb.shape == (3, 4, 3) and float(frame.depth_m[0, 0]) == 2.0
        assert (frame.min_range_m, frame.max_range_m) == (0.8, 4.0)


def test_a_stale_frame_is_refused(server: FakeRosbridge) -> None:
    with RosRobot(config(server.url, message_timeout_s=0.3, max_frame_age_s=0.5)) as robot:
        server.wait_subscribed(TOPICS.odometry, TOPICS.rgb, TOPICS.depth, TOPICS.camera_info)
        publish_frame(server, 1.0)
        publish_odom(server, 1.0, Pose2D(0.0, 0.0, 0.0))
        publish_odom(server, 3.0, Pose2D(0.0, 0.0, 0.0))  # the robot clock is 2 s past the frame
        assert eventually(lambda: robot.now_s() == 3.0)
        with pytest.raises(RobotTimeoutError, match=r"newer than 0\.5 s \(the newest is 2\.00 s old"):
            robot.capture()


def test_the_frame_is_posed_by_odometry_interpolated_at_its_stamp(server: FakeRosbridge) -> None:
    with RosRobot(config(server.url)) as robot:
        server.wait_subscribed(TOPICS.odometry, TOPICS.rgb, TOPICS.depth, TOPICS.camera_info)
        publish_odom(server, 1.0, Pose2D(0.0, 0.0, 0.0))
        publish_frame(server, 1.1, depth_stamp_s=1.12)  # depth 20 ms after the RGB: paired
        publish_odom(server, 1.2, Pose2D(1.0, 0.0, math.pi / 2))
        with pytest.warns(RuntimeWarning, match="default camera mount"):  # tf_timeout_s 0: no tf is waited for
            frame = robot.capture()
    expected = Pose2D(0.5, 0.0, math.pi / 4).as_matrix() @ turtlebot2_camera_mount()
    assert frame.stamp_s == 1.1
    np.testing.assert_allclose(frame.T_world_camera, expected, atol=1e-9)


def test_the_camera_mount_comes_from_tf_static(server: FakeRosbridge) -> None:
    T_base_link = make_transform(np.eye(3), (0.0, 0.0, 0.1))
    T_link_optical = make_transform(rot_z(0.3), (0.2, 0.0, 0.5))
    with RosRobot(config(server.url, tf_timeout_s=2.0)) as robot:
        server.wait_subscribed(TOPICS.tf_static, TOPICS.tf, TOPICS.odometry, TOPICS.rgb)
        server.publish(TOPICS.tf_static, m.tf_message([
            m.transform_stamped(0.0, "base_footprint", "base_link", T_base_link),
            m.transform_stamped(0.0, "base_link", "camera_rgb_optical_frame", T_link_optical)]))
        server.publish(TOPICS.tf, m.tf_message([m.transform_stamped(2.0, "odom", "base_footprint", np.eye(4))]))
        publish_odom(server, 2.0, Pose2D(1.0, 2.0, 0.0))
        publish_frame(server, 2.0)
        frame = robot.capture()
    np.testing.assert_allclose(frame.T_world_camera, Pose2D(1.0, 2.0, 0.0).as_matrix() @ T_base_link @ T_link_optical,
                               atol=1e-9)


def test_odometry_carries_the_bumper_and_the_clock_prefers_clock(server: FakeRosbridge) -> None:
    with RosRobot(config(server.url)) as robot:
        server.wait_subscribed(TOPICS.odometry, TOPICS.bumper, TOPICS.clock)
        publish_odom(server, 5.0, Pose2D(1.0, 0.0, 0.0))
        assert eventually(lambda: robot.now_s() == 5.0)
        server.publish(TOPICS.bumper, m.bumper_event(m.LEFT, m.PRESSED))
        assert eventually(lambda: robot.odometry().bumper_pressed)
        assert robot.odometry().bumper_bearing_rad == pytest.approx(math.radians(60.0))
        server.publish(TOPICS.bumper, m.bumper_event(m.LEFT, m.RELEASED))
        assert eventually(lambda: not robot.odometry().bumper_pressed)
        server.publish(TOPICS.clock, m.clock_message(7.5))
        assert eventually(lambda: robot.now_s() == 7.5)  # /clock, once published, is the robot clock


def test_odometry_that_stopped_while_the_clock_runs_is_refused(server: FakeRosbridge) -> None:
    with RosRobot(config(server.url)) as robot:
        server.wait_subscribed(TOPICS.odometry, TOPICS.clock)
        publish_odom(server, 5.0, Pose2D(1.0, 0.0, 0.0))
        server.publish(TOPICS.clock, m.clock_message(5.4))
        assert eventually(lambda: robot.now_s() == 5.4)
        assert robot.odometry().pose.x_m == 1.0  # 0.4 s old: within max_odometry_age_s
        server.publish(TOPICS.clock, m.clock_message(6.0))
        assert eventually(lambda: robot.now_s() == 6.0)
        with pytest.raises(RobotTimeoutError, match=f"no {TOPICS.odometry} within 1.0 s: .*newer than 0.5 s"):
            robot.odometry()  # a base driver that stalled: not a pose to drive on


def test_the_watchdog_stops_a_silent_method(server: FakeRosbridge) -> None:
    def stream() -> None:  # a robot whose clock runs: odometry at 20 Hz
        t = 0.0
        while not done.is_set():
            publish_odom(server, t, Pose2D(0.0, 0.0, 0.0))
            t += 0.05
            time.sleep(0.05)

    done = threading.Event()
    with RosRobot(config(server.url, watchdog_s=0.2)) as robot:
        server.wait_subscribed(TOPICS.odometry)
        feeder = threading.Thread(target=stream, daemon=True)
        feeder.start()
        try:
            robot.command_velocity(VelocityCommand(5.0, -9.0))  # clipped to the limits
            robot.tick()
            sent = server.published(TOPICS.velocity)
            assert [m.twist_to_command(s) for s in sent] == [VelocityCommand(0.7, -math.pi)]
            assert server.wait_for(lambda: len(server.published(TOPICS.velocity)) == 2, 2.0)
            assert m.twist_to_command(server.published(TOPICS.velocity)[1]) == VelocityCommand(0.0, 0.0)
            time.sleep(0.5)
            assert len(server.published(TOPICS.velocity)) == 2  # once per silence
        finally:
            done.set()
            feeder.join(2.0)


def lockstep_server(delay_s: float) -> FakeRosbridge:
    """A served twin in lockstep: one 0.1 s step per velocity message, then /odom and /clock."""
    clock = [0.0]

    def step(server: FakeRosbridge, topic: str, msg: dict[str, Any]) -> None:
        if topic != TOPICS.velocity:
            return
        clock[0] = round(clock[0] + 0.1, 9)
        command = m.twist_to_command(msg)

        def publish() -> None:
            publish_odom(server, clock[0], Pose2D(command.linear_mps * clock[0], 0.0, 0.0))
            server.publish(TOPICS.clock, m.clock_message(clock[0]))

        threading.Timer(delay_s, publish).start()

    return FakeRosbridge(step)


def test_lockstep_tick_waits_for_the_clock() -> None:
    server = lockstep_server(delay_s=0.3)
    try:
        with RosRobot(config(server.url, lockstep=True, watchdog_s=0.1)) as robot:
            server.wait_subscribed(TOPICS.odometry, TOPICS.clock)
            publish_odom(server, 0.0, Pose2D(0.0, 0.0, 0.0))
            server.publish(TOPICS.clock, m.clock_message(0.0))
            assert eventually(lambda: robot.now_s() == 0.0)
            robot.command_velocity(VelocityCommand(0.2, 0.0))
            start = time.monotonic()
            robot.tick()
            assert time.monotonic() - start >= 0.25  # it waited for the step
            assert robot.now_s() == pytest.approx(0.1) and robot.odometry().pose.x_m == pytest.approx(0.02)
            robot.tick()
            assert robot.now_s() == pytest.approx(0.2)
            time.sleep(0.3)  # no watchdog in lockstep: exactly one message per tick
            assert len(server.published(TOPICS.velocity)) == 2
            server.publish(TOPICS.clock, m.clock_message(0.2))
            publish_frame(server, 0.1)  # an old frame is not the one at the clock
            threading.Timer(0.2, publish_frame, (server, 0.2)).start()
            assert robot.capture().stamp_s == pytest.approx(0.2)
    finally:
        server.stop()


def test_lockstep_against_a_robot_that_does_not_step(server: FakeRosbridge) -> None:
    with RosRobot(config(server.url, lockstep=True, step_timeout_s=0.4)) as robot:
        server.wait_subscribed(TOPICS.clock)
        server.publish(TOPICS.clock, m.clock_message(3.0))
        assert eventually(lambda: robot.now_s() == 3.0)
        with pytest.raises(RobotTimeoutError, match=r"does not step on commands.*finder serve --lockstep"):
            robot.tick()


def test_a_dropped_connection_raises_on_the_next_call(server: FakeRosbridge) -> None:
    robot = RosRobot(config(server.url))
    try:
        server.wait_subscribed(TOPICS.odometry)
        publish_odom(server, 1.0, Pose2D(0.0, 0.0, 0.0))
        assert eventually(lambda: robot.odometry().stamp_s == 1.0)
        server.drop_clients()
        deadline = time.monotonic() + 3.0
        with pytest.raises(RobotConnectionError, match="was lost"):
            while time.monotonic() < deadline:
                robot.odometry()
                time.sleep(0.02)
        with pytest.raises(RobotConnectionError):
            robot.capture()
    finally:
        start = time.monotonic()
        robot.close()
        assert time.monotonic() - start < 1.0


def test_close_publishes_a_zero_velocity(server: FakeRosbridge) -> None:
    robot = RosRobot(config(server.url))
    robot.command_velocity(VelocityCommand(0.3, 0.5))
    robot.close()
    assert server.wait_for(lambda: len(server.published(TOPICS.velocity)) == 1)
    assert m.twist_to_command(server.published(TOPICS.velocity)[0]) == VelocityCommand(0.0, 0.0)
    with pytest.raises(RobotConnectionError, match="closed"):
        robot.odometry()
    robot.close()  # idempotent


def test_reports_reach_the_server(server: FakeRosbridge) -> None:
    with RosRobot(config(server.url)) as robot:
        robot.report_found("tv", 12.0, Pose2D(1.0, 2.0, 0.5))
        robot.report_status(True, "all_found", ["tv"])
        assert server.wait_for(lambda: bool(server.published(TOPICS.status)))
    found = m.found_from_message(server.published(TOPICS.found)[0])
    assert found == m.FoundReport("tv", 12.0, Pose2D(1.0, 2.0, 0.5))
    assert m.status_from_message(server.published(TOPICS.status)[0]).found == ("tv",)

