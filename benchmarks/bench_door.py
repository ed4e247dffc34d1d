"""The robot's door over the socket: what rosbridge costs between the method and the served twin.

Run: .venv/bin/python benchmarks/bench_door.py [--kinect 320x240] [--ticks 200] [--seconds 20]

1. Lockstep (``finder serve --lockstep``, the CI mode): the method's robot (``RosRobot``) ticks
   and captures every control period; per tick the time for a velocity command to step the twin and
   the new frame to arrive and decode, against the same tick + capture in-process (the ratio is the
   door's overhead in this run).
2. Real time (``finder serve``): a client subscribed to the Kinect's RGB and depth counts the frames
   it receives and decodes per wall second, and measures the round trip of a small message
   (published on a topic it is itself subscribed to) while the twin streams.

Both sides run on this machine; the figures include rendering (the furniture a real detector needs:
Sweet Home 3D models, EGL), JSON + base64 encoding and decoding, and the loopback socket.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

from finder.robot import Robot
from finder.ros import messages as m
from finder.ros.bridge import RosbridgeConnection
from finder.ros.robot import RosRobot
from finder.ros.robot_config import RosRobotConfig
from finder.types import VelocityCommand
from twin.config_files import override
from twin.episode.config import EpisodeConfig, perception_settings
from twin.episode.scene import build_scene, spawn_scene
from twin.ros.rosbridge_server import RosbridgeServer
from twin.ros.served_twin import ServeConfig, ServedTwin
from twin.sim.kinect_config import KinectConfig
from twin.sim.simulation import Simulation

COMMAND = VelocityCommand(0.15, 0.3)  # a slow arc: the view changes every frame
PING_TOPIC = "/bench/ping"
PING_PERIOD_S = 0.2


def episode_config(width_px: int, height_px: int, steps: int) -> EpisodeConfig:
    return override(EpisodeConfig(), {
        **perception_settings("ssd"), "world.seed": 4, "task.max_decision_steps": steps,
        "robot.turtlebot.kinect": KinectConfig(width_px=width_px, height_px=height_px),
    })


def tick_and_capture_ms(robot: Robot, ticks: int) -> float:
    """Median ms of a command, a control tick and a capture."""
    times = []
    for _ in range(ticks):
        t0 = time.perf_counter()
        robot.command_velocity(COMMAND)
        robot.tick()
        robot.capture()
        times.append(time.perf_counter() - t0)
    return 1e3 * statistics.median(times)


def in_process_ms(config: EpisodeConfig, ticks: int) -> float:
    """Median ms of one tick + capture of the twin's TurtleBot2 in this process."""
    scene = build_scene(config)
    with Simulation(config.robot.sim) as sim:
        return tick_and_capture_ms(spawn_scene(sim, scene, config).robot, ticks)


def served(config: EpisodeConfig, serve: ServeConfig, out_dir: Path) -> tuple[RosbridgeServer, ServedTwin,
                                                                                threading.Thread]:
    server = RosbridgeServer(port=0).__enter__()
    twin = ServedTwin(config, server, serve, out_dir)
    thread = threading.Thread(target=twin.run, daemon=True)
    thread.start()
    return server, twin, thread


def lockstep_ms(config: EpisodeConfig, ticks: int, out_dir: Path) -> float:
    """Median ms of one tick + capture through rosbridge against ``finder serve --lockstep``."""
    server, twin, thread = served(config, ServeConfig(lockstep=True, depth_encoding="32FC1"), out_dir)
    try:
        door = RosRobotConfig(url=f"ws://127.0.0.1:{server.port}", lockstep=True,
                              min_range_m=config.robot.turtlebot.kinect.min_range_m,
                              max_range_m=config.robot.turtlebot.kinect.max_range_m)
        with RosRobot(door) as robot:
            robot.capture()
            return tick_and_capture_ms(robot, ticks)
    finally:
        twin.stop()
        thread.join(30.0)
        server.__exit__(None, None, None)


class StreamProbe:
    """Counts decoded frames and times the round trip of pings over one rosbridge connection."""

    def __init__(self, url: str) -> None:
        self.frames = {"rgb": 0, "depth": 0}
        self.sent: dict[int, float] = {}
        self.round_trips_s: list[float] = []
        self.connection = RosbridgeConnection(url, 10.0, lambda: None)
        topics = ServeConfig().topics
        self.connection.subscribe(topics.rgb, "sensor_msgs/Image", self._rgb, queue_length=1)
        self.connection.subscribe(topics.depth, "sensor_msgs/Image", self._depth, queue_length=1)
        self.connection.subscribe(PING_TOPIC, "std_msgs/String", self._pong)
        self.connection.advertise(PING_TOPIC, "std_msgs/String")

    def _rgb(self, msg: dict[str, object]) -> None:
        m.image_to_rgb(msg)
        self.frames["rgb"] += 1

    def _depth(self, msg: dict[str, object]) -> None:
        m.image_to_depth_m(msg)
        self.frames["depth"] += 1

    def _pong(self, msg: dict[str, object]) -> None:
        sent = self.sent.pop(int(str(msg["data"])), None)
        if sent is not None:
            self.round_trips_s.append(time.perf_counter() - sent)

    def ping(self, k: int) -> None:
        self.sent[k] = time.perf_counter()
        self.connection.publish(PING_TOPIC, {"data": str(k)})


def real_time(config: EpisodeConfig, seconds: float, out_dir: Path, camera_hz: float | None = None
              ) -> tuple[float, float, float, float]:
    """(RGB frames/s, depth frames/s received and decoded, median and 95th-percentile round trip in ms)."""
    server, twin, thread = served(config, ServeConfig(camera_hz=camera_hz), out_dir)
    try:
        probe = StreamProbe(f"ws://127.0.0.1:{server.port}")
        velocity = ServeConfig().topics.velocity
        probe.connection.advertise(velocity, "geometry_msgs/Twist")
        time.sleep(2.0)  # the first frames: the renderer warms up
        start = dict(probe.frames)
        t0, k = time.perf_counter(), 0
        while time.perf_counter() - t0 < seconds:
            probe.connection.publish(velocity, m.twist_message(COMMAND))  # within the Kobuki's command timeout
            probe.ping(k)
            k += 1
            time.sleep(PING_PERIOD_S)
        elapsed = time.perf_counter() - t0
        rates = [(probe.frames[key] - start[key]) / elapsed for key in ("rgb", "depth")]
        probe.connection.close()
    finally:
        twin.stop()
        thread.join(30.0)
        server.__exit__(None, None, None)
    rtt_ms = 1e3 * np.asarray(probe.round_trips_s)
    return rates[0], rates[1], float(np.median(rtt_ms)), float(np.percentile(rtt_ms, 95))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--kinect", default="320x240", help="WxH of the Kinect")
    parser.add_argument("--ticks", type=int, default=200, help="control ticks of the lockstep comparison")
    parser.add_argument("--seconds", type=float, default=20.0, help="wall seconds of the real-time stream")
    parser.add_argument("--camera-hz", type=float, default=None, help="the served Kinect's rate (default 10 Hz)")
    parser.add_argument("--real-time-only", action="store_true", help="skip the lockstep comparison")
    args = parser.parse_args()
    width, height = (int(v) for v in args.kinect.split("x"))
    config = episode_config(width, height, steps=10_000)
    with tempfile.TemporaryDirectory() as tmp:
        print(f"Kinect {width}x{height}, Sweet Home 3D furniture, {config.robot.sim.renderer} renderer, house 4")
        if not args.real_time_only:
            local = in_process_ms(config, args.ticks)
            door = lockstep_ms(config, args.ticks, Path(tmp) / "lockstep")
            print(f"lockstep tick + capture: {door:.1f} ms through rosbridge vs {local:.1f} ms in-process "
                  f"(x{door / local:.2f}); {1e3 / door:.1f} control ticks/s with a frame each")
        rgb_hz, depth_hz, rtt_median, rtt_p95 = real_time(config, args.seconds, Path(tmp) / "real_time",
                                                          args.camera_hz)
    asked = "every control tick (10 Hz)" if args.camera_hz is None else f"{args.camera_hz:g} Hz"
    print(f"real time, camera {asked}: {rgb_hz:.1f} RGB + {depth_hz:.1f} depth frames/s received and decoded; "
          f"round trip of a small message {rtt_median:.1f} ms median, {rtt_p95:.1f} ms p95")


if __name__ == "__main__":
    main()
