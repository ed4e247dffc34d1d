"""The served twin on a small seeded house, driven by a raw rosbridge client on the loopback."""

from __future__ import annotations

import json
import math
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from finder.errors import ConfigError
from finder.ros import messages as m
from finder.types import Pose2D
from tests.small_house import small_episode
from tests.twin.ros.raw_client import RawClient, wait_until
from tests.twin.sim.helpers import make_robot
from twin.commands.serve import banner
from twin.config_files import override
from twin.episode.config import EpisodeConfig
from twin.evaluation.row import EpisodeRow
from twin.ros.rosbridge_server import RosbridgeServer
from twin.ros.served_twin import ServeConfig, ServedTwin
from twin.sim.sim_config import SimConfig
from twin.sim.simulation import Simulation
from twin.trials.results_io import read_results

pytestmark = pytest.mark.sim

# The smoke episode's small house; task seed 1 starts within a metre of a plant, one of its two targets.
CONFIG = small_episode({"world.seed": 1, "task.seed": 1, "task.n_targets": 2, "task.max_decision_steps": 10})
TOPICS = ServeConfig().topics
DT_S = 0.1
STEP_ORDER = [TOPICS.odometry, TOPICS.rgb, TOPICS.depth, TOPICS.camera_info, TOPICS.clock]


def _twist(linear_mps: float, angular_radps: float) -> dict[str, Any]:
    return {"linear": {"x": linear_mps, "y": 0.0, "z": 0.0}, "angular": {"x": 0.0, "y": 0.0, "z": angular_radps}}


@dataclass
class Served:
    server: RosbridgeServer
    twin: ServedTwin
    thread: threading.Thread
    result: dict[str, EpisodeRow] = field(default_factory=dict)

    def row(self, timeout_s: float = 30.0) -> EpisodeRow:
        self.thread.join(timeout_s)
        assert not self.thread.is_alive(), "the served episode did not end"
        return self.result["row"]


@contextmanager
def served(config: EpisodeConfig, serve: ServeConfig, out_dir: Path | None = None) -> Iterator[Served]:
    with RosbridgeServer(port=0) as server:
        twin = ServedTwin(config, server, serve, out_dir)
        result: dict[str, EpisodeRow] = {}
        thread = threading.Thread(target=lambda: result.setdefault("row", twin.run()), daemon=True)
        thread.start()
        handle = Served(server, twin, thread, result)
        try:
            yield handle
        finally:
            twin.stop()
            thread.join(30.0)


def _subscribe_all(client: RawClient, server: RosbridgeServer) -> None:
    """The latched mount first: a latched message comes on subscription, so subscribed after the step's
    topics it could arrive after the initial clock and fall into the first step's messages."""
    for topic in (TOPICS.tf_static, TOPICS.map, TOPICS.bumper, *STEP_ORDER):
        client.subscribe(topic)
    wait_until(lambda: server.subscriber_count(STEP_ORDER[-1]) == 1)


def _until_clock(client: RawClient, t_s: float, limit: int = 200) -> list[dict[str, Any]]:
    """Messages until the clock reads ``t_s`` (bounded)."""
    out: list[dict[str, Any]] = []
    while len(out) < limit:
        message = client.recv()
        out.append(message)
        if message["topic"] == TOPICS.clock and abs(m.clock_to_s(message["msg"]) - t_s) < 1e-6:
            return out
    raise AssertionError(f"no clock at {t_s} s in {limit} messages")


def _drive(client: RawClient, n: int, linear_mps: float = 0.3, angular_radps: float = 0.2) -> None:
    for _ in range(n):
        client.send({"op": "publish", "topic": TOPICS.velocity, "msg": _twist(linear_mps, angular_radps)})


def _done(client: RawClient, **extra: Any) -> None:
    report = {"done": True, "stop_reason": "no_frontier", "found": [], **extra}
    client.send({"op": "publish", "topic": TOPICS.status, "msg": {"data": json.dumps(report)}})


def test_lockstep_steps_one_period_per_command_in_order_and_serves_the_mount(tmp_path: Path) -> None:
    with served(CONFIG, ServeConfig(lockstep=True), tmp_path) as run, RawClient(run.server.port) as client:
        _subscribe_all(client, run.server)
        initial = _until_clock(client, 0.0)  # latched: the state at t0, before any command
        by_topic = {msg["topic"]: msg["msg"] for msg in initial}
        assert set(by_topic) == {*STEP_ORDER, TOPICS.tf_static, TOPICS.map}
        transforms = {(parent, child): T for parent, child, T in m.transforms_in(by_topic[TOPICS.tf_static])}
        with Simulation(SimConfig(renderer="tiny")) as sim:
            mount = make_robot(sim).T_footprint_optical
        assert set(transforms) == {("base_footprint", "camera_rgb_optical_frame"), ("map", "odom")}
        np.testing.assert_allclose(transforms["base_footprint", "camera_rgb_optical_frame"], mount, atol=1e-6)
        np.testing.assert_allclose(transforms["map", "odom"], np.eye(4), atol=1e-12)  # odometry starts at the truth
        grid = by_topic[TOPICS.map]
        info, cells = grid["info"], np.array(grid["data"]).reshape(grid["info"]["height"], grid["info"]["width"])
        assert grid["header"]["frame_id"] == "map" and info["resolution"] == 0.05
        assert set(np.unique(cells)) == {-1, 0, 100}  # unknown outside, free floor, walls
        start = run.twin.scene.start  # the robot starts on free floor
        row_, col = (int((start.y_m - info["origin"]["position"]["y"]) / 0.05),
                     int((start.x_m - info["origin"]["position"]["x"]) / 0.05))
        assert cells[row_, col] == 0
        assert m.image_to_depth_m(by_topic[TOPICS.depth]).shape == (120, 160)
        assert by_topic[TOPICS.depth]["encoding"] == "16UC1" and by_topic[TOPICS.rgb]["encoding"] == "rgb8"
        n = 7
        _drive(client, n)
        steps = _until_clock(client, n * DT_S)
        assert client.recv_all(quiet_s=0.3) == []  # exactly n steps: no more messages
        assert [s["topic"] for s in steps] == STEP_ORDER * n
        stamps = [m.clock_to_s(s["msg"]) if s["topic"] == TOPICS.clock else m.stamp_to_s(s["msg"]["header"]["stamp"])
                  for s in steps]
        np.testing.assert_allclose(stamps, np.repeat(np.arange(1, n + 1) * DT_S, len(STEP_ORDER)), atol=1e-9)
        last_odom = m.odometry_pose_twist(steps[-5]["msg"])
        assert last_odom[2] > 0.05  # moving forward
        _done(client, decision_steps=3, method="vlfm")
        row = run.row()
    assert row.error is None and row.stop_reason == "no_frontier" and row.decision_steps == 3
    assert row.method == "vlfm"  # the method the client ran, not the serve config's
    assert row.sim_time_s == pytest.approx(n * DT_S) and row.path_length_m > 0.0
    assert read_results(tmp_path / "results.jsonl") == [row]


def test_claims_are_judged_at_the_true_pose_and_the_row_is_written(tmp_path: Path) -> None:
    with served(CONFIG, ServeConfig(lockstep=True, camera_hz=5.0), tmp_path) as run:
        assert run.twin.scene.targets == ("plant", "toilet")
        with RawClient(run.server.port) as client:
            _subscribe_all(client, run.server)
            _until_clock(client, 0.0)
            _drive(client, 2, 0.0, 0.0)
            steps = _until_clock(client, 2 * DT_S)
            assert [s["topic"] for s in steps] == [TOPICS.odometry, TOPICS.clock, *STEP_ORDER]  # a frame every 2
            for label in ("plant", "plant", "toilet", "chair"):  # found, repeated (ignored), false, not a target
                claim = m.found_message(label, 0.1, Pose2D(0.0, 0.0, 0.0))
                client.send({"op": "publish", "topic": TOPICS.found, "msg": claim})
            _done(client)
            row = run.row()
    assert row.found == ("plant",) and row.false_claims == ("toilet", "chair") and not row.success
    assert row.progress == 0.5 and row.stop_reason == "no_frontier"
    assert row.decision_steps == 0  # not reported: the decisions 0.2 s held at 2.5 Hz
    assert math.isfinite(row.optimal_length_m) and row.config_hash is not None
    assert read_results(tmp_path / "results.jsonl") == [row]


def test_the_budget_of_simulated_time_ends_a_lockstep_episode() -> None:
    config = override(CONFIG, {"task.max_decision_steps": 1})  # 0.4 s: 4 control periods
    serve = ServeConfig(lockstep=True, end_grace_s=1.0)  # the client sends no status: the grace is waited out
    with served(config, serve) as run, RawClient(run.server.port) as client:
        client.subscribe(TOPICS.clock)
        _until_clock(client, 0.0)
        _drive(client, 6)
        row = run.row()
    assert row.stop_reason == "budget" and row.decision_steps == 1 and row.error is None
    assert row.sim_time_s == pytest.approx(0.4)


def test_lockstep_is_deterministic() -> None:
    def odometry() -> list[tuple[float, Pose2D, float, float]]:
        with served(CONFIG, ServeConfig(lockstep=True, camera_hz=2.5)) as run, RawClient(run.server.port) as client:
            client.subscribe(TOPICS.odometry)
            client.subscribe(TOPICS.clock)
            _until_clock(client, 0.0)
            _drive(client, 8, 0.3, -0.5)
            got = [m.odometry_pose_twist(s["msg"]) for s in _until_clock(client, 0.8) if s["topic"] == TOPICS.odometry]
            return got

    first, second = odometry(), odometry()
    assert len(first) == 8 and first == second


def test_real_time_command_timeout_stops_the_robot_and_stop_writes_the_row(tmp_path: Path) -> None:
    serve = ServeConfig(camera_hz=1.0)  # real time; no camera subscriber, so nothing is rendered
    with served(CONFIG, serve, tmp_path) as run, RawClient(run.server.port) as client:
        client.subscribe(TOPICS.odometry)
        wait_until(lambda: run.server.subscriber_count(TOPICS.odometry) == 1)
        _drive(client, 1, 0.3, 0.0)  # one command, then silence
        odometry: list[tuple[float, float]] = []  # (stamp, forward speed)
        deadline = time.monotonic() + 10.0
        while time.monotonic() < deadline and (not odometry or odometry[-1][0] < 2.0):
            stamp_s, _, linear_mps, _ = m.odometry_pose_twist(client.recv()["msg"])
            odometry.append((stamp_s, linear_mps))
        run.twin.stop()
        row = run.row()
    assert odometry[-1][0] >= 2.0, "real time did not advance"
    start_s = odometry[0][0]
    peak = max(v for _, v in odometry)
    assert peak > 0.15  # it obeyed the command
    # 0.6 s without a command: zero velocity, reached within 0.6 s more at 0.5 m/s^2
    assert all(abs(v) < 0.02 for t, v in odometry if t > start_s + 1.5)
    assert row.error is not None and "interrupted" in row.error
    assert read_results(tmp_path / "results.jsonl") == [row]


def test_banner_prints_the_client_line_with_the_map_bounds() -> None:
    with RosbridgeServer(port=0) as server:
        twin = ServedTwin(replace(CONFIG), server, ServeConfig(lockstep=True))
        text = banner(twin, server, "127.0.0.1")
    x0, y0, x1, y1 = twin.scene.world.bounds
    bounds = " ".join(repr(v) for v in (x0 - 1, y0 - 1, x1 + 1, y1 + 1))  # exact: the in-process map's extent
    assert f"finder run --robot ws://127.0.0.1:{server.port} --targets plant toilet --map-bounds {bounds}" in text
    assert "--world-seed 1 --seed 1" in text  # the method's random streams, as in-process
    assert text.rstrip().endswith("--lockstep") and "plant, toilet" in text


def test_a_new_client_takes_over_after_one_leaves_mid_episode() -> None:
    with served(CONFIG, ServeConfig(lockstep=True, camera_hz=2.5)) as run:
        with RawClient(run.server.port) as first:
            first.subscribe(TOPICS.clock)
            _until_clock(first, 0.0)
            _drive(first, 3)
            _until_clock(first, 0.3)
        wait_until(lambda: run.server.client_count == 0)
        with RawClient(run.server.port) as second:
            second.subscribe(TOPICS.clock)
            _until_clock(second, 0.3)  # latched: where the episode stands
            _drive(second, 2)
            _until_clock(second, 0.5)
            _done(second)
            row = run.row()
    assert row.error is None and row.sim_time_s == pytest.approx(0.5)


def test_the_serve_command_line_builds_the_episode(tmp_path: Path) -> None:
    from finder.errors import ConfigError
    from twin.cli import build_parser
    from twin.commands.serve import served_config

    parser = build_parser()
    config = served_config(parser.parse_args(["serve", "--lockstep", "--targets", "2", "--seed", "5"]))
    assert (config.task.n_targets, config.task.targets, config.task.seed, config.world.seed) == (2, None, 5, 4)
    assert (config.world.assets, config.robot.sim.renderer) == ("sh3d", "egl")  # for the client's SSD
    args = parser.parse_args(["serve", "--targets", "sofa", "tv", "--world-seed", "1", "--assets", "primitive",
                              "--steps", "20", "--depth-encoding", "32FC1", "--camera-hz", "5"])
    config = served_config(args)
    assert (config.task.targets, config.world.seed, config.world.assets) == (("sofa", "tv"), 1, "primitive")
    assert config.budget_s == pytest.approx(8.0) and (args.depth_encoding, args.camera_hz) == ("32FC1", 5.0)
    with pytest.raises(ConfigError, match="not both"):
        served_config(parser.parse_args(["serve", "--world", str(tmp_path / "w.json"), "--world-seed", "1"]))
    with pytest.raises(ConfigError, match="must divide"):
        ServeConfig(camera_hz=3.0).ticks_per_frame(10.0)


def test_lockstep_refuses_a_camera_that_misses_decision_ticks() -> None:
    with RosbridgeServer(port=0) as server, pytest.raises(ConfigError, match="a frame every 10 ticks misses"):
        ServedTwin(CONFIG, server, ServeConfig(lockstep=True, camera_hz=1.0))  # decisions every 4 ticks
