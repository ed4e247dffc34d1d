"""One twin episode behind a topic server: the TurtleBot2 a remote method drives over ROS topics, through
a rosbridge server (:mod:`twin.ros.rosbridge_server`) or on the ROS 2 graph (:mod:`twin.ros.ros2_server`).

The twin publishes what a TurtleBot2 publishes (:mod:`twin.ros.robot_topics`): ``/odom`` and its
``/tf`` after every control tick (10 Hz by default), the Kinect's RGB, registered depth and camera
info at ``camera_hz`` of simulated time, bumper events on press and release, ``/tf_static`` and
``/map`` (latched) and ``/clock`` after each tick. The real Kinect streams 30 fps; the default here is
one frame per control tick (10 Hz), what rendering affords on 2 cores. It applies the latest
``geometry_msgs/Twist`` of the velocity topic with the Kobuki's command timeout: zero velocity when no
command came for ``cmd_timeout_s`` of simulated time (a client that disconnects leaves a robot that
stops).

Two time modes:

- real time (default): physics advances with wall time (times ``real_time_factor``), from the
  moment the first client connects; when rendering cannot keep up the twin says so once
  (:mod:`twin.ros.pacing`). Nobody subscribed to a camera topic: no frame is rendered.
- lockstep (deterministic, for CI): every velocity message advances exactly one control period,
  after which the twin publishes ``/odom``, the camera topics if a frame is due, then ``/clock``
  (a client that waits for the clock has the whole step). Before the first command it publishes the
  odometry, a frame and the clock at t0; these topics are latched, so a late subscriber sees them.

Evaluation stays here (:class:`twin.ros.referee.Referee`): claims on the found topic are judged at
the true pose; the episode ends on a ``done`` status or at the simulated-time budget
(``EpisodeConfig.budget_s``), and its :class:`twin.evaluation.row.EpisodeRow` goes to
``OUT/results.jsonl`` in the bench's format. ``stop()`` (or Ctrl-C in ``run``) ends it early: the
row so far is written with its ``error`` saying so.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

from finder.errors import ConfigError
from finder.rates import ticks_per
from finder.ros.topics import RosTopics
from finder.types import STOP, VelocityCommand
from twin.episode.config import EpisodeConfig
from twin.episode.evaluated_robot import EpisodeTruth
from twin.episode.run import episode_row
from twin.episode.scene import build_scene, spawn_scene
from twin.evaluation.row import EpisodeRow
from twin.ros.inbox import Claim, Command, Event, Inbox, Status
from twin.ros.map_message import occupancy_message
from twin.ros.pacing import Pacer
from twin.ros.referee import Referee
from twin.ros.robot_topics import RobotTopics
from twin.ros.topic_server import TopicServer
from twin.sim.robot import TurtleBot2
from twin.sim.simulation import Simulation
from twin.trials.provenance import code_version, config_hash
from twin.trials.results_io import ResultsWriter

LOG = logging.getLogger(__name__)
POLL_S = 0.05  # how often a waiting loop looks at its stop flag


@dataclass(frozen=True)
class ServeConfig:
    """How the twin is served (see the module docstring). ``camera_hz`` None: a frame every control tick."""

    lockstep: bool = False
    real_time_factor: float = 1.0
    cmd_timeout_s: float = 0.6  # the Kobuki's
    camera_hz: float | None = None
    depth_encoding: Literal["16UC1", "32FC1"] = "16UC1"  # openni's registered depth is 16UC1 millimetres
    topics: RosTopics = field(default_factory=RosTopics)
    lag_ratio: float = 0.9  # warn when real time runs slower than this fraction of real_time_factor
    idle_timeout_s: float = 60.0  # lockstep: wall time without a client (after one came) that ends the episode
    end_grace_s: float = 10.0  # wall time the method has, after the served budget, to report its claims and end
    # (beyond a method's step timeout: one cut off mid-decision by the budget notices only then)

    def __post_init__(self) -> None:
        if not 0.0 < self.real_time_factor <= 100.0 or not self.cmd_timeout_s > 0.0:
            raise ConfigError("ServeConfig: real_time_factor must be in (0, 100] and cmd_timeout_s positive")
        if not self.idle_timeout_s > 0.0 or not self.end_grace_s >= 0.0:
            raise ConfigError("ServeConfig: idle_timeout_s must be positive and end_grace_s at least 0")
        if self.camera_hz is not None and not self.camera_hz > 0.0:
            raise ConfigError(f"ServeConfig.camera_hz must be positive, got {self.camera_hz}")
        if self.depth_encoding not in ("16UC1", "32FC1"):
            raise ConfigError(f"ServeConfig.depth_encoding must be 16UC1 or 32FC1, got {self.depth_encoding!r}")

    def ticks_per_frame(self, control_hz: float) -> int:
        """Control ticks between frames; the camera rate must divide the control rate."""
        if self.camera_hz is None:
            return 1
        n = ticks_per(control_hz, self.camera_hz)
        if n is None:
            raise ConfigError(f"camera rate {self.camera_hz:g} Hz must divide the control rate {control_hz:g} Hz "
                              f"(e.g. {control_hz:g}, {control_hz / 2:g} or {control_hz / 5:g} Hz)")
        return n


@dataclass
class _Run:
    """The episode in progress, on the simulation thread."""

    robot: TurtleBot2
    truth: EpisodeTruth
    referee: Referee
    publisher: RobotTopics
    t0_s: float
    ticks: int = 0
    command: VelocityCommand = STOP
    last_command_s: float = -math.inf  # simulated time of the latest velocity message
    idle: bool = False  # ended because the client left (lockstep)


class ServedTwin:
    """One served episode: build it (``scene`` is ready for the banner), then ``run`` it to its end."""

    def __init__(self, config: EpisodeConfig, server: TopicServer, serve: ServeConfig | None = None,
                 out_dir: Path | None = None) -> None:
        self.config = config
        self.serve = serve or ServeConfig()
        self.scene = build_scene(config)
        self._server = server
        self._out_dir = out_dir
        self._ticks_per_frame = self.serve.ticks_per_frame(config.robot.sim.control_hz)
        per_decision = config.method.agent.ticks_per_decision(config.robot.sim.control_dt_s)
        if self.serve.lockstep and per_decision % self._ticks_per_frame:
            raise ConfigError(f"in lockstep the method captures the frame of its decision tick: a frame every "
                              f"{self._ticks_per_frame} ticks misses decisions every {per_decision}; choose a "
                              "camera rate that divides the decision rate")
        self._inbox = Inbox()
        self._stop = threading.Event()
        self._listening = False

    def stop(self) -> None:
        """End the episode at the next tick (any thread); ``run`` returns the row so far."""
        self._stop.set()

    def run(self) -> EpisodeRow:
        wall_start = time.perf_counter()
        if not self._listening:
            self._inbox.listen(self._server, self.serve.topics)
            self._listening = True
        config, interrupted = self.config, False
        with Simulation(config.robot.sim) as sim:
            robot = spawn_scene(sim, self.scene, config, segmentation=False).robot
            truth = EpisodeTruth(robot)
            publisher = RobotTopics(self._server, self.serve.topics, self.serve.depth_encoding, self.serve.lockstep)
            topics = self.serve.topics
            publisher.tf_static(robot.now_s(), robot.T_footprint_optical)
            publisher.map(occupancy_message(self.scene.world, robot.now_s(), topics.map_frame, topics.ros2))
            run = _Run(robot, truth, Referee(self.scene, truth), publisher, robot.now_s())
            failure: BaseException | None = None
            try:
                if self.serve.lockstep:
                    self._lockstep(run)
                else:
                    self._real_time(run)
                self._await_report(run)
            except KeyboardInterrupt:
                interrupted = True
            except Exception as error:  # the row so far is written, then the error goes on
                failure = error
            elapsed_s = robot.now_s() - run.t0_s
            interrupted = interrupted or (self._stop.is_set() and not self._ended(run))
            outcome = run.referee.outcome(elapsed_s, config.method.agent.decision_hz, config.task.max_decision_steps)
            row = episode_row(config, self.scene, outcome, truth.true_path, sim.time_s,
                              time.perf_counter() - wall_start, robot)
        if run.referee.method is not None:  # the row names the method that searched, not the serve config's
            row = dataclasses.replace(row, method=run.referee.method)
        if failure is not None:
            row = dataclasses.replace(row, error=f"{type(failure).__name__}: {failure}")
        elif run.idle:
            row = dataclasses.replace(row, error=f"no client for {self.serve.idle_timeout_s:g} s: the method left")
        if interrupted and failure is None:
            row = dataclasses.replace(row, error=f"interrupted after {elapsed_s:.1f} s of simulated time")
        row = dataclasses.replace(row, config_hash=config_hash(config), code_version=code_version())
        if self._out_dir is not None:
            with ResultsWriter(self._out_dir / "results.jsonl") as writer:
                writer.write(row)
        if failure is not None:
            raise failure
        return row

    # -- the two time modes -------------------------------------------------------------------------------
    def _lockstep(self, run: _Run) -> None:
        self._publish_state(run, render=True)
        clients_seen, alone_since = False, math.inf
        while not self._over(run):
            event = self._inbox.get(POLL_S)
            if isinstance(event, Command):
                self._step(run, event.command, render=(run.ticks + 1) % self._ticks_per_frame == 0)
            elif event is not None:
                self._judge(run, event)
            if self._server.client_count > 0:
                clients_seen, alone_since = True, math.inf
            elif clients_seen:  # time stands still without commands: a client that left would hang the episode
                alone_since = min(alone_since, time.perf_counter())
                if time.perf_counter() - alone_since > self.serve.idle_timeout_s:
                    run.idle = True
                    return

    def _await_report(self, run: _Run) -> None:
        """After the served budget, the method's last claims and its status: wait for them a little (while
        a client is there), so a method that ends with the budget is judged on everything it declared."""
        deadline = time.perf_counter() + self.serve.end_grace_s
        while not run.referee.done and not self._stop.is_set() and self._server.client_count > 0:
            if time.perf_counter() > deadline:
                LOG.warning("the method sent no status within %.1f s of the end of the budget", self.serve.end_grace_s)
                return
            event = self._inbox.get(POLL_S)
            if event is not None and not isinstance(event, Command):
                self._judge(run, event)

    def _real_time(self, run: _Run) -> None:
        while self._server.client_count == 0 and not self._stop.is_set():
            self._server.wait_for_clients(1, POLL_S)
        pacer = Pacer(run.robot.control_period_s, self.serve.real_time_factor, self.serve.lag_ratio)
        while not self._over(run):
            while (event := self._inbox.get()) is not None:
                if isinstance(event, Command):
                    run.command, run.last_command_s = event.command, run.robot.now_s()
                else:
                    self._judge(run, event)
            if run.referee.done:
                break
            if run.robot.now_s() - run.last_command_s > self.serve.cmd_timeout_s + 1e-9:
                run.command = STOP  # the Kobuki's command timeout
            due = (run.ticks + 1) % self._ticks_per_frame == 0
            render = due and run.publisher.camera_subscribed()
            self._step(run, run.command, render)
            pacer.tick_done(render, self._stop)

    # -- one tick -------------------------------------------------------------------------------------------
    def _step(self, run: _Run, command: VelocityCommand, render: bool) -> None:
        run.robot.command_velocity(command)
        run.robot.tick()
        run.truth.true_path.append(run.robot.ground_truth_pose())
        run.ticks += 1
        self._publish_state(run, render)

    def _publish_state(self, run: _Run, render: bool) -> None:
        """Odometry (and bumper events), the frame if ``render``, then the clock: the order of one step."""
        run.publisher.odometry(run.robot.odometry())
        if render:
            run.publisher.frame(run.robot.capture())
        run.publisher.clock(run.robot.now_s())

    def _judge(self, run: _Run, event: Event) -> None:
        if isinstance(event, Claim):
            run.referee.claim(event.report)
        elif isinstance(event, Status):
            run.referee.status(event.report)

    def _ended(self, run: _Run) -> bool:
        """The episode's own end: the method is done, or the budget of simulated time is spent."""
        return run.referee.done or run.robot.now_s() - run.t0_s >= self.config.budget_s - 1e-9

    def _over(self, run: _Run) -> bool:
        return self._stop.is_set() or self._ended(run)
