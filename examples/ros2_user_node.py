"""A ROS 2 node of a user's own, written against nothing but rclpy and the standard messages: it listens to
a TurtleBot2 (the twin's `finder serve --transport ros2`, or a real one on kobuki_ros), reports the rate of
each stream, and drives the robot in a slow arc with geometry_msgs/Twist, as teleoperation or a
navigation stack would.

    ROS_DOMAIN_ID=7 python examples/ros2_user_node.py --seconds 10

It prints one line per topic (messages per wall second), the distance the odometry moved while driving,
and the simulated time /clock advanced; it exits 1 if the odometry or the camera stayed silent.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Callable
from typing import Any

import rclpy
import rclpy.duration
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from rclpy.qos import qos_profile_sensor_data
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import CameraInfo, Image

STREAMS: dict[str, tuple[Any, Any]] = {  # topic -> (type, QoS depth or profile)
    "/odom": (Odometry, 10),
    "/camera/rgb/image_raw": (Image, qos_profile_sensor_data),
    "/camera/depth_registered/image_raw": (Image, qos_profile_sensor_data),
    "/camera/rgb/camera_info": (CameraInfo, qos_profile_sensor_data),
    "/clock": (Clock, qos_profile_sensor_data),
}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seconds", type=float, default=10.0, help="how long to listen and drive")
    parser.add_argument("--velocity-topic", default="/commands/velocity", help="kobuki_ros's velocity input")
    parser.add_argument("--linear", type=float, default=0.15, help="forward speed, m/s")
    parser.add_argument("--angular", type=float, default=0.3, help="turn rate, rad/s")
    args = parser.parse_args()

    rclpy.init()
    node = rclpy.create_node("user_node")
    counts = dict.fromkeys(STREAMS, 0)
    last: dict[str, Any] = {}

    def listener(topic: str) -> Callable[[object], None]:
        def on_message(msg: object) -> None:
            counts[topic] += 1
            last[topic] = msg
        return on_message

    for topic, (msg_type, qos) in STREAMS.items():
        node.create_subscription(msg_type, topic, listener(topic), qos)
    velocity = node.create_publisher(Twist, args.velocity_topic, 10)

    command = Twist()
    command.linear.x, command.angular.z = args.linear, args.angular
    start = time.perf_counter()
    start_odom, start_clock = None, None
    next_command = start
    while time.perf_counter() - start < args.seconds:
        rclpy.spin_once(node, timeout_sec=0.01)
        if start_odom is None and "/odom" in last:
            start_odom = last["/odom"]
        if start_clock is None and "/clock" in last:
            start_clock = last["/clock"]
        if time.perf_counter() >= next_command:  # 10 Hz: well within the Kobuki's 0.6 s command timeout
            velocity.publish(command)
            next_command += 0.1
    velocity.publish(Twist())  # stop, and let the robot acknowledge it before this node leaves
    velocity.wait_for_all_acked(rclpy.duration.Duration(seconds=1.0))
    elapsed = time.perf_counter() - start
    for topic in STREAMS:
        print(f"{topic}: {counts[topic] / elapsed:.1f} Hz ({counts[topic]} messages)")
    moved = 0.0
    if start_odom is not None:
        a, b = start_odom.pose.pose.position, last["/odom"].pose.pose.position
        moved = math.hypot(b.x - a.x, b.y - a.y)
    advanced = 0.0
    if start_clock is not None:
        t0, t1 = start_clock.clock, last["/clock"].clock
        advanced = (t1.sec - t0.sec) + (t1.nanosec - t0.nanosec) * 1e-9
    print(f"odometry moved {moved:.2f} m; /clock advanced {advanced:.1f} s in {elapsed:.1f} s of wall time")
    node.destroy_node()
    rclpy.shutdown()
    return 0 if counts["/odom"] and counts["/camera/rgb/image_raw"] else 1


if __name__ == "__main__":
    sys.exit(main())
