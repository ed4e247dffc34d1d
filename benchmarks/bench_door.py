"""The robot's door: what rosbridge and ROS 2 (DDS) cost between the method and the served twin, in one run.

Run: .venv/bin/python benchmarks/bench_door.py [--kinect 320x240 640x480] [--transports rosbridge ros2]
     [--ticks 200] [--seconds 20] [--episode-steps 40]

Per Kinect size:
1. Lockstep (``finder serve --lockstep``, the CI mode): the method's robot (``RosRobot``) ticks and
   captures every control period; per tick the time for a velocity command to step the twin and the
   new frame to arrive and decode, against the same tick + capture in-process (the ratio is the door's
   overhead in this run).
2. Real time (``finder serve``): a client subscribed to the Kinect's RGB and depth counts the frames
   it receives and decodes per wall second, and measures command-to-odometry latency: from a velocity
   command sent to the robot at rest to the first odometry that moves (the twin applies commands at
   its 10 Hz control tick, so half a period is the floor).
Then one lockstep Finder episode (SSD, ``--episode-steps`` decisions, 160x120): decision steps per wall
second, from the first decision to the last, in-process and through each door (the served twin in its
own process, ``finder run`` in this one).

Both sides run on this machine; the figures include rendering (the furniture a real detector needs:
Sweet Home 3D models, EGL), message encoding and decoding, and the loopback.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from finder.robot import Robot
from finder.ros import messages as m
from finder.ros.bridge import RosbridgeConnection
from finder.ros.dds import Ros2Connection
from finder.ros.robot import RosRobot
from finder.ros.robot_config import RosRobotConfig
from finder.ros.topics import RosTopics
from finder.types import STOP, VelocityCommand
from twin.config_files import override
from twin.episode.config import EpisodeConfig, perception_settings
from twin.episode.scene import build_scene, spawn_scene
from twin.ros.ros2_server import Ros2Server
from twin.ros.rosbridge_server import RosbridgeServer
from twin.ros.served_twin import ServeConfig, ServedTwin
from twin.sim.kinect_config import KinectConfig
from twin.sim.simulation import Simulation

COMMAND = VelocityCommand(0.15, 0.3)  # a slow arc: the view changes every frame
START = VelocityCommand(0.2, 0.0)
MOVING_MPS = 0.01
LATENCY_SAMPLES = 10
BANNER_LINES = 30  # `finder serve` prints the `finder run` line within these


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


def topics_of(transport: str) -> RosTopics:
    return RosTopics.ros2_defaults() if transport == "ros2" else RosTopics()


def served(config: EpisodeConfig, serve: ServeConfig, out_dir: Path, transport: str
           ) -> tuple[RosbridgeServer | Ros2Server, ServedTwin, threading.Thread]:
    serve = replace(serve, topics=topics_of(transport))
    server = (Ros2Server(serve.topics.odometry, serve.lockstep) if transport == "ros2" else RosbridgeServer(port=0))
    server.__enter__()
    twin = ServedTwin(config, server, serve, out_dir)
    thread = threading.Thread(target=twin.run, daemon=True)
    thread.start()
    return server, twin, thread


def url_of(server: RosbridgeServer | Ros2Server) -> str:
    return f"ws://127.0.0.1:{server.port}" if isinstance(server, RosbridgeServer) else "ros2"


def lockstep_ms(config: EpisodeConfig, ticks: int, out_dir: Path, transport: str) -> float:
    """Median ms of one tick + capture through the door against ``finder serve --lockstep``."""
    server, twin, thread = served(config, ServeConfig(lockstep=True, depth_encoding="32FC1"), out_dir, transport)
    try:
        door = RosRobotConfig(url=url_of(server), topics=topics_of(transport), lockstep=True,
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
    """Counts decoded frames and times command-to-odometry over one connection of either transport."""

    def __init__(self, url: str, topics: RosTopics) -> None:
        self.frames = {"rgb": 0, "depth": 0}
        self.topics = topics
        self.speed_mps = 0.0
        self.moved = threading.Event()
        self.connection: RosbridgeConnection | Ros2Connection
        if url == "ros2":
            self.connection = Ros2Connection(topics.odometry, topics.message_type("odometry"), 10.0, lambda: None,
                                             name="bench_probe")
        else:
            self.connection = RosbridgeConnection(url, 10.0, lambda: None)
        self.connection.subscribe(topics.rgb, topics.message_type("rgb"), self._rgb, 1, qos="sensor")
        self.connection.subscribe(topics.depth, topics.message_type("depth"), self._depth, 1, qos="sensor")
        self.connection.subscribe(topics.odometry, topics.message_type("odometry"), self._odometry)
        self.connection.advertise(topics.velocity, topics.message_type("velocity"))
        self.connection.await_robot()

    def _rgb(self, msg: dict[str, object]) -> None:
        m.image_to_rgb(msg)
        self.frames["rgb"] += 1

    def _depth(self, msg: dict[str, object]) -> None:
        m.image_to_depth_m(msg)
        self.frames["depth"] += 1

    def _odometry(self, msg: dict[str, object]) -> None:
        self.speed_mps = abs(m.odometry_pose_twist(msg)[2])
        if self.speed_mps > MOVING_MPS:
            self.moved.set()

    def command(self, command: VelocityCommand) -> None:
        self.connection.publish(self.topics.velocity, m.twist_message(command))

    def latency_s(self) -> float | None:
        """Stop the robot, then the wall time from a forward command to the first odometry that moves."""
        deadline = time.perf_counter() + 5.0
        while self.speed_mps > MOVING_MPS and time.perf_counter() < deadline:
            self.command(STOP)
            time.sleep(0.05)
        time.sleep(0.3)
        self.moved.clear()
        sent = time.perf_counter()
        self.command(START)
        if not self.moved.wait(2.0):
            return None
        return time.perf_counter() - sent


def real_time(config: EpisodeConfig, seconds: float, out_dir: Path, transport: str, camera_hz: float | None = None
              ) -> tuple[float, float, float, float]:
    """(RGB frames/s, depth frames/s received and decoded, median and 95th-percentile command-to-odometry ms)."""
    server, twin, thread = served(config, ServeConfig(camera_hz=camera_hz), out_dir, transport)
    try:
        probe = StreamProbe(url_of(server), topics_of(transport))
        time.sleep(2.0)  # the first frames: the renderer warms up
        start = dict(probe.frames)
        t0 = time.perf_counter()
        while time.perf_counter() - t0 < seconds:
            probe.command(COMMAND)  # within the Kobuki's command timeout
            time.sleep(0.1)
        elapsed = time.perf_counter() - t0
        rates = [(probe.frames[key] - start[key]) / elapsed for key in ("rgb", "depth")]
        latencies = [s for s in (probe.latency_s() for _ in range(LATENCY_SAMPLES)) if s is not None]
        probe.connection.close()
    finally:
        twin.stop()
        thread.join(30.0)
        server.__exit__(None, None, None)
    ms = 1e3 * np.asarray(latencies or [np.nan])
    return rates[0], rates[1], float(np.median(ms)), float(np.percentile(ms, 95))


def episode_steps_per_s(steps: int, out_dir: Path, transports: list[str]) -> dict[str, float]:
    """Decision steps per wall second of one lockstep Finder episode with SSD, in-process and through each door."""
    import json

    from twin.cli import main
    from twin.config_files import dump_config
    from twin.episode.run import run_episode_traced

    config = override(episode_config(160, 120, steps), {"task.n_targets": 2, "perception.detector": "ssd"})
    decided: list[float] = []
    run_episode_traced(config, observer=lambda agent, frame: decided.append(time.perf_counter()))
    rates = {"in-process": (len(decided) - 1) / (decided[-1] - decided[0])}
    config_file = out_dir / "episode.yaml"
    config_file.write_text(dump_config(config))
    for transport in transports:
        serve = subprocess.Popen(
            [sys.executable, "-m", "twin.cli", "serve", "--transport", transport, "--lockstep", "--port", "0",
             "--config", str(config_file), "--out", str(out_dir / f"serve-{transport}")],
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        try:
            assert serve.stdout is not None
            banner: list[str] = []
            while len(banner) < BANNER_LINES and "finder run " not in (banner[-1] if banner else ""):
                banner.append(serve.stdout.readline() or "(the server ended)")
            if "finder run " not in banner[-1]:
                raise RuntimeError("".join(banner))
            command = banner[-1].split("finder run ", 1)[1]
            if main(["run", *command.split(), "--out", str(out_dir / f"run-{transport}")]) != 0:
                raise RuntimeError(f"finder run over {transport} failed")
            walls = [s["wall_s"] for s in json.loads((out_dir / f"run-{transport}" / "run.json").read_text())["steps"]]
            rates[transport] = (len(walls) - 1) / (walls[-1] - walls[0])
            serve.communicate(timeout=60.0)
        finally:
            serve.kill()
    return rates


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--kinect", nargs="+", default=["320x240", "640x480"], help="WxH of the Kinect")
    default_transports = ["rosbridge", "ros2"] if importlib.util.find_spec("rclpy") else ["rosbridge"]
    parser.add_argument("--transports", nargs="+", choices=("rosbridge", "ros2"), default=default_transports)
    parser.add_argument("--ticks", type=int, default=200, help="control ticks of the lockstep comparison")
    parser.add_argument("--seconds", type=float, default=20.0, help="wall seconds of the real-time stream")
    parser.add_argument("--camera-hz", type=float, default=None, help="the served Kinect's rate (default 10 Hz)")
    parser.add_argument("--episode-steps", type=int, default=40, help="decisions of the episode comparison (0: none)")
    args = parser.parse_args()
    os.environ.setdefault("ROS_DOMAIN_ID", str(1 + os.getpid() % 100))  # a domain of this run's own
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    asked = "every control tick (10 Hz)" if args.camera_hz is None else f"{args.camera_hz:g} Hz"
    with tempfile.TemporaryDirectory() as tmp:
        for size in args.kinect:
            width, height = (int(v) for v in size.split("x"))
            config = episode_config(width, height, steps=10_000)
            print(f"Kinect {width}x{height}, Sweet Home 3D furniture, {config.robot.sim.renderer} renderer, house 4")
            local = in_process_ms(config, args.ticks)
            print(f"  in-process tick + capture: {local:.1f} ms")
            for transport in args.transports:
                out = Path(tmp) / f"{transport}-{size}"
                door = lockstep_ms(config, args.ticks, out / "lockstep", transport)
                rgb_hz, depth_hz, latency, latency_p95 = real_time(config, args.seconds, out / "real_time", transport,
                                                                   args.camera_hz)
                print(f"  {transport}: lockstep tick + capture {door:.1f} ms (x{door / local:.2f} in-process, "
                      f"{1e3 / door:.1f} ticks/s with a frame each); real time, camera {asked}: {rgb_hz:.1f} RGB + "
                      f"{depth_hz:.1f} depth frames/s received and decoded; command to odometry {latency:.0f} ms "
                      f"median, {latency_p95:.0f} ms p95")
        if args.episode_steps > 0:
            rates = episode_steps_per_s(args.episode_steps, Path(tmp), args.transports)
            print(f"lockstep Finder episode, SSD, 160x120, {args.episode_steps} decisions: "
                  + ", ".join(f"{name} {rate:.2f} decision steps/s" for name, rate in rates.items()))


if __name__ == "__main__":
    main()
