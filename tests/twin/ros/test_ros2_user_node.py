"""`finder serve --transport ros2` against other processes: a user's own rclpy node
(examples/ros2_user_node.py, nothing of the project's) hears the twin's streams in real time at the
served rate (a frame and an odometry every 0.1 s of simulated time) and drives the robot with Twist
messages; and `finder run` outlives a twin killed under it."""

from __future__ import annotations

import importlib.util
import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.twin.ros.domains import private_domain

pytestmark = [pytest.mark.sim, pytest.mark.slow]

ROS2 = importlib.util.find_spec("rclpy") is not None and importlib.util.find_spec("tf2_msgs") is not None
EXAMPLE = Path(__file__).parents[3] / "examples" / "ros2_user_node.py"
LISTEN_S = 6.0
SERVED_HZ = 10.0  # one frame and one odometry per control tick


@pytest.mark.skipif(not ROS2, reason="needs the ros2 extra (make install)")
def test_a_users_rclpy_node_hears_the_twin_at_its_rate_and_drives_it(tmp_path: Path) -> None:
    env = {**os.environ, "ROS_DOMAIN_ID": private_domain(2), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    serve = subprocess.Popen(  # the tiny renderer and primitive furniture: the streams, not the pixels, are tested
        [sys.executable, "-m", "twin.cli", "serve", "--transport", "ros2", "--assets", "primitive", "--steps", "200",
         "--out", str(tmp_path / "serve")],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
    try:
        assert serve.stdout is not None
        deadline = time.monotonic() + 60.0
        while time.monotonic() < deadline and "finder run" not in (serve.stdout.readline() or "finder run"):
            pass
        user = subprocess.run([sys.executable, str(EXAMPLE), "--seconds", str(LISTEN_S)], capture_output=True,
                              text=True, env=env, timeout=60.0)
    finally:
        serve.kill()
        serve.wait(10.0)
    assert user.returncode == 0, user.stdout + user.stderr
    rates = {topic: float(hz) for topic, hz in re.findall(r"^(/\S+): ([\d.]+) Hz", user.stdout, re.M)}
    assert set(rates) == {"/odom", "/camera/rgb/image_raw", "/camera/depth_registered/image_raw",
                          "/camera/rgb/camera_info", "/clock"}
    for topic, hz in rates.items():  # real time on a shared machine: at least half the served rate, never more
        assert SERVED_HZ / 2 <= hz <= SERVED_HZ * 1.1, (topic, user.stdout)
    moved = float(re.search(r"odometry moved ([\d.]+) m", user.stdout).group(1))  # type: ignore[union-attr]
    assert moved > 0.3  # 0.15 m/s for most of the listening time


@pytest.mark.skipif(not ROS2, reason="needs the ros2 extra (make install)")
def test_finder_run_survives_the_twin_killed_mid_episode(tmp_path: Path) -> None:
    """The served twin killed (SIGKILL: no goodbye on the graph) while Finder drives it: `finder run` stops at
    its next missed step with an error naming the robot, and run.json keeps every decision made before."""
    env = {**os.environ, "ROS_DOMAIN_ID": private_domain(3), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    serve = subprocess.Popen(
        [sys.executable, "-m", "twin.cli", "serve", "--transport", "ros2", "--lockstep", "--assets", "primitive",
         "--steps", "500", "--out", str(tmp_path / "serve")],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
    run = None
    try:
        assert serve.stdout is not None
        command = ""
        deadline = time.monotonic() + 60.0
        while time.monotonic() < deadline and not command:
            line = serve.stdout.readline()
            command = line.split("finder run ", 1)[1] if "finder run " in line else ""
        assert command, "no banner"
        run = subprocess.Popen([sys.executable, "-m", "twin.cli", "run", *command.split(), "--out", str(tmp_path)],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
        assert run.stdout is not None
        while "step 10/" not in (line := run.stdout.readline()):
            assert line, "finder run ended before its tenth decision"
        serve.kill()
        out, _ = run.communicate(timeout=60.0)
    finally:
        serve.kill()
        if run is not None:
            run.kill()
    assert run.returncode != 0 and "does not step on commands" in out and "did it exit?" in out, out
    log = json.loads((tmp_path / "run.json").read_text())
    assert log["error"] is not None and "does not step on commands" in log["error"]
    assert log["decision_steps"] >= 10 and len(log["steps"]) == log["decision_steps"]
