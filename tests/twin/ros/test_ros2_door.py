"""The door over ROS 2 (real DDS, in this process, on a private domain): a robot found by its odometry, a
topic of the wrong type, a camera that never publishes, a robot that leaves, a second twin refused."""

from __future__ import annotations

import time
from collections.abc import Iterator
from dataclasses import replace

import pytest

from finder.errors import ConfigError
from finder.ros import messages as m
from finder.ros.fields import RosMessageError
from finder.ros.robot_config import RosRobotConfig
from finder.ros.topics import RosTopics
from finder.types import STOP, CameraIntrinsics, Pose2D
from tests.twin.ros.domains import private_domain

pytest.importorskip("rclpy")
pytest.importorskip("tf2_msgs.msg", reason="make install builds tf2_msgs (ros2_interfaces/build.sh)")

from finder.ros.bridge import RobotConnectionError, RobotTimeoutError
from finder.ros.robot import RosRobot
from twin.ros.ros2_server import Ros2Server

pytestmark = pytest.mark.slow  # real DDS: discovery and timeouts of seconds
TOPICS = RosTopics.ros2_defaults()


@pytest.fixture(autouse=True)
def domain_of_this_test(monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
    """A domain of this test process alone, discovery on this machine only."""
    monkeypatch.setenv("ROS_DOMAIN_ID", private_domain(0))
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    yield


def door(**changes: object) -> RosRobotConfig:
    defaults: dict[str, object] = {"url": "ros2", "topics": TOPICS, "connect_timeout_s": 5.0, "message_timeout_s": 1.5,
                                   "tf_timeout_s": 0.0, "watchdog_s": None}
    return RosRobotConfig(**{**defaults, **changes})  # type: ignore[arg-type]


def publish_odometry(server: Ros2Server, stamp_s: float) -> None:
    server.publish(TOPICS.odometry, TOPICS.message_type("odometry"),
                   m.odometry_message(stamp_s, Pose2D(1.0, 2.0, 0.5), 0.0, 0.0, ros2=True))


def test_a_robot_is_found_by_its_odometry_read_through_the_door_and_stopped_on_close() -> None:
    commands: list[dict[str, object]] = []
    with Ros2Server(TOPICS.odometry) as server:
        server.advertise(TOPICS.odometry, TOPICS.message_type("odometry"), qos="reliable")
        server.on_message(TOPICS.velocity, commands.append, TOPICS.message_type("velocity"))
        with RosRobot(door()) as robot:
            deadline = time.monotonic() + 5.0
            while time.monotonic() < deadline:  # until the subscription has matched and heard one
                publish_odometry(server, 3.0)
                try:
                    reading = robot.odometry()
                    break
                except RobotTimeoutError:
                    continue
            assert reading.stamp_s == 3.0 and reading.pose.x_m == 1.0 and reading.pose.yaw_rad == pytest.approx(0.5)
            assert robot.url.startswith("ros2 (ROS_DOMAIN_ID ")
            assert server.wait_for_clients(1, timeout_s=5.0)  # the robot's velocity publisher, heard
        deadline = time.monotonic() + 5.0
        while not commands and time.monotonic() < deadline:
            time.sleep(0.02)
    assert [m.twist_to_command(c) for c in commands] == [m.twist_to_command(m.twist_message(STOP))]  # close: a stop


def test_nobody_publishing_the_odometry_is_a_connection_error_naming_it() -> None:
    with pytest.raises(RobotConnectionError, match=r"no publisher of /odom on ROS_DOMAIN_ID \d+ within 0.5 s.*finder "
                                                   "topics"):
        RosRobot(door(connect_timeout_s=0.5))


def test_a_topic_of_another_type_is_refused_with_both_types() -> None:
    with Ros2Server("/unclaimed") as server:
        server.advertise(TOPICS.odometry, "std_msgs/msg/String")
        with pytest.raises(RosMessageError, match="/odom carries std_msgs/msg/String, not nav_msgs/msg/Odometry"):
            RosRobot(door())


def test_a_camera_that_never_publishes_names_its_topic() -> None:
    with Ros2Server(TOPICS.odometry) as server:
        server.advertise(TOPICS.odometry, TOPICS.message_type("odometry"))
        server.advertise(TOPICS.camera_info, TOPICS.message_type("camera_info"), qos="sensor")
        info = m.intrinsics_to_camera_info(CameraIntrinsics(4, 3, 3.0, 3.0, 2.0, 1.5), 0.0, "cam", ros2=True)
        with RosRobot(door()) as robot:
            deadline = time.monotonic() + 5.0
            while time.monotonic() < deadline:  # camera info and odometry, but never an image
                server.publish(TOPICS.camera_info, TOPICS.message_type("camera_info"), info)
                publish_odometry(server, 1.0)
                try:
                    robot.camera_intrinsics  # noqa: B018
                    break
                except RobotTimeoutError:
                    continue
            with pytest.raises(RobotTimeoutError, match=r"no /camera/rgb/image_raw within 1\.5 s.*nobody publishes "
                                                        r"/camera/rgb/image_raw on ROS_DOMAIN_ID"):
                robot.capture()


def test_a_robot_that_leaves_is_a_lost_connection() -> None:
    server = Ros2Server(TOPICS.odometry)
    server.start()
    server.advertise(TOPICS.odometry, TOPICS.message_type("odometry"))
    with RosRobot(door()) as robot:
        server.close()  # its participant says goodbye: the robot's odometry publisher leaves the graph
        deadline = time.monotonic() + 10.0
        while robot._bridge.is_connected and time.monotonic() < deadline:
            time.sleep(0.05)
        with pytest.raises(RobotConnectionError, match="lost"):
            robot.odometry()


def test_a_second_twin_on_the_domain_is_refused() -> None:
    with Ros2Server(TOPICS.odometry) as first:
        first.advertise(TOPICS.odometry, TOPICS.message_type("odometry"))
        with pytest.raises(ConfigError, match="another node already publishes /odom on ROS_DOMAIN_ID"):
            Ros2Server(TOPICS.odometry, discovery_s=10.0).start()  # refused as it sees the first (slow under load)


def test_a_ros2_door_needs_ros2_types() -> None:
    with pytest.raises(ConfigError, match=r"needs topics\.ros2"):
        RosRobotConfig(url="ros2", topics=replace(TOPICS, ros2=False))
