"""``finder topics``: the ROS 2 graph of ROS_DOMAIN_ID as the door sees it, for a machine whose only ROS 2 is the
project's wheels (where ROS 2 is installed, ``ros2 topic list -t`` and ``ros2 topic hz`` say the same).

Lists every topic with its types and its publisher and subscriber counts; ``--hz S`` also listens to each
topic (best effort, so any publisher matches) for S seconds and prints the rate each one arrived at, so
that a robot's streams can be checked before the first drive.
"""

from __future__ import annotations

import argparse
import time
from typing import Any

DISCOVERY_S = 1.5  # how long to listen to the graph before listing it


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = subparsers.add_parser("topics", help="list the ROS 2 graph's topics (types, publishers, rates)")
    parser.add_argument("--hz", type=float, default=None, metavar="S",
                        help="also measure each topic's rate over S seconds")
    parser.add_argument("--wait", type=float, default=DISCOVERY_S, metavar="S",
                        help=f"seconds of discovery before listing (default {DISCOVERY_S:g})")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from finder.errors import ConfigError
    from finder.ros.dds import Ros2Node

    if args.hz is not None and not args.hz > 0.0:
        raise ConfigError("--hz must be a positive number of seconds")
    node = Ros2Node("finder_topics")
    try:
        time.sleep(max(0.0, args.wait))
        graph = sorted(node.topic_types().items())
        counts = {topic: (node.node.count_publishers(topic), node.node.count_subscribers(topic)) for topic, _ in graph}
        rates = _rates(node, graph, args.hz) if args.hz is not None else {}  # subscribes: counted before
        print(f"ROS_DOMAIN_ID {node.domain_id}: {len(graph)} topics")
        for topic, types in graph:
            rate = "" if topic not in rates else f"  {rates[topic]:.1f} Hz"
            print(f"  {topic} [{', '.join(types)}] {counts[topic][0]} pub, {counts[topic][1]} sub{rate}")
    finally:
        node.close()
    return 0


def _rates(node: Any, graph: list[tuple[str, list[str]]], seconds: float) -> dict[str, float]:
    """Messages per second on each topic whose type this machine can read."""
    from finder.errors import FinderError
    from finder.ros.qos import rclpy_profile
    from finder.ros.ros2_messages import ros2_message_class

    counts: dict[str, int] = {}
    subscriptions = []
    for topic, types in graph:
        try:
            cls = ros2_message_class(types[0])
        except FinderError:
            continue  # a type without its package here: listed, not measured
        counts[topic] = 0

        def count(_msg: Any, topic: str = topic) -> None:
            counts[topic] += 1

        subscriptions.append(node.node.create_subscription(cls, topic, count, rclpy_profile("sensor")))
    time.sleep(seconds)
    return {topic: n / seconds for topic, n in counts.items()}
