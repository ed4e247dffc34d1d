"""``finder run``: a method searching on a robot over rosbridge or ROS 2: a real TurtleBot2, or the served twin.

The method is built exactly as an episode in the twin builds it (:func:`twin.episode.run.run_episode`):
the same configuration (``--config``, the EpisodeConfig's method, perception and seeds), the same
detector and scene scorer, and the planner and method random streams of the episode's seeds
(:func:`twin.episode.config.episode_seeds`). Only real detectors cross the door: the twin's
ground-truth camera reads the simulator's segmentation, which a robot does not publish.

The agent steps to the decision-step budget. Each target it declares found is published on
``/finder/found`` and the end on ``/finder/status`` (the served twin judges them; a real robot
ignores them). ``DIR/run.json`` holds the targets, what was declared found, the stop reason, the
decision steps, the robot time and, per decision step, the robot clock, the odometry pose, the
velocity last commanded and the wall time since the search began.
"""

from __future__ import annotations

import argparse
import json
import time
from contextlib import ExitStack
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from finder.errors import ConfigError, FinderError
from twin.commands.perception_options import add_weights_argument, chosen_detector, weights_change
from twin.commands.recording_options import add_recording_arguments, open_recorder
from twin.config_files import add_config_argument
from twin.episode.detector_names import DETECTOR_NAMES, GROUND_TRUTH_DETECTORS

if TYPE_CHECKING:
    from finder.agent.state import FoundTarget
    from finder.mapping.grid import GridSpec
    from finder.methods import AgentLike
    from finder.perception.detector import Detector
    from finder.perception.embedding import TextEmbedder
    from finder.perception.scene_scorer import SceneScorer
    from finder.ros.robot import RosRobot
    from finder.ros.robot_config import RosRobotConfig
    from finder.types import Pose2D
    from twin.episode.config import EpisodeConfig
    from twin.recording.recorder import Recorder

DEFAULT_MAP_SIZE_M = 30.0  # without --map-bounds: a square this wide centred on the first odometry pose
PROGRESS_EVERY = 10  # decision steps between progress lines


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = subparsers.add_parser("run", help="a method searching on a robot over rosbridge or ROS 2 (or `finder "
                                               "serve`)")
    parser.add_argument("--robot", required=True, metavar="ws://HOST:9090|ros2",
                        help="the robot's rosbridge address, or ros2: the ROS 2 graph of ROS_DOMAIN_ID over DDS (a "
                             "TurtleBot2 on kobuki_ros, or `finder serve --transport ros2`)")
    parser.add_argument("--targets", nargs="+", default=None, metavar="CATEGORY",
                        help="what to find (default: the config's task.targets)")
    parser.add_argument("--method", default=None,
                        help="a method of finder.method_config.METHODS (default: the config's, finder)")
    add_config_argument(parser)
    parser.add_argument("--steps", type=int, default=None, help="decision-step budget (default: the config's)")
    parser.add_argument("--map-bounds", type=float, nargs=4, default=None, metavar=("X0", "Y0", "X1", "Y1"),
                        help=f"the map's extent in the odom frame, m (default: {DEFAULT_MAP_SIZE_M:g} m square "
                             "around the start)")
    parser.add_argument("--seed", type=int, default=None, help="the episode seed (task.seed) of the method's streams")
    parser.add_argument("--world-seed", type=int, default=None,
                        help="world.seed, the other half of the method's streams' seed (as the served episode's)")
    parser.add_argument("--lockstep", action="store_true",
                        help="the robot steps one control period per command (`finder serve --lockstep`)")
    parser.add_argument("--detector", choices=DETECTOR_NAMES, default=None,  # the others refused with a why
                        help="ssd (the default without --config): SSD-MobileNet-v2 COCO on the robot's RGB; "
                             "yolo: a COCO YOLO ONNX export from --detector-weights")
    add_weights_argument(parser)
    parser.add_argument("--connect-timeout", type=float, default=10.0, metavar="S",
                        help="seconds to wait for the robot's rosbridge to answer (ros2: for its odometry to appear)")
    parser.add_argument("--door", type=Path, default=None, metavar="FILE.yaml",
                        help="the robot's topics, timeouts, watchdog and camera mount (fields of "
                             "finder.ros.robot_config.RosRobotConfig; default: a TurtleBot2 on ROS 1's bringup, or "
                             "with --robot ros2 on kobuki_ros)")
    parser.add_argument("--velocity-topic", default=None, metavar="TOPIC",
                        help="where velocity commands go (default /mobile_base/commands/velocity, over ros2 "
                             "/commands/velocity; a stack with a mux: /cmd_vel_mux/input/navi)")
    parser.add_argument("--ros2", action="store_true", help="ROS 2 message type names (pkg/msg/Type)")
    parser.add_argument("--out", type=Path, default=Path("out/run"), help="output directory (run.json)")
    add_recording_arguments(parser)
    parser.set_defaults(func=run)


@dataclass(frozen=True)
class StepRecord:
    """One decision step as the robot saw it: its clock, its odometry pose, the velocity last commanded, and the
    wall time since the search began (where the time of a decision goes, on the robot)."""

    stamp_s: float
    x_m: float
    y_m: float
    yaw_rad: float
    linear_mps: float
    angular_radps: float
    wall_s: float


@dataclass
class RunLog:
    """What a run has done so far: kept when the run fails half-way, so ``run.json`` still says it."""

    found: list[FoundTarget] = field(default_factory=list)  # declared, with the robot time and odometry pose
    steps: list[StepRecord] = field(default_factory=list)
    stop_reason: str | None = None
    error: str | None = None


def run_config(args: argparse.Namespace) -> EpisodeConfig:
    """The episode configuration the method is built from, with the command line's values."""
    from twin.config_files import episode_config, override

    detector = chosen_detector(args) or (None if args.config is not None else "ssd")
    targets = None if args.targets is None else tuple(_targets(args.targets))
    config = episode_config(args.config, {"world.seed": args.world_seed, "task.seed": args.seed,
                                          "task.max_decision_steps": args.steps,
                                          "task.targets": targets, "method.name": args.method,
                                          "perception.detector": detector, **weights_change(args)})
    if config.perception.detector in GROUND_TRUTH_DETECTORS:
        raise ConfigError(f"detector {config.perception.detector!r} is the twin's ground-truth camera, which reads "
                          "the simulator's segmentation: it does not reach a robot over rosbridge; use --detector ssd "
                          "(or yolo)")
    if config.task.targets is None:
        raise ConfigError("give the targets to find: --targets tv sofa (or task.targets in --config)")
    return override(config, {"task.targets": tuple(_targets(list(config.task.targets)))})


def _targets(names: list[str]) -> list[str]:
    from finder.vocabulary import require_category

    targets = [require_category(name) for name in names]
    if len(set(targets)) != len(targets):
        raise ConfigError(f"--targets names a category twice: {' '.join(names)}")
    return targets


def episode_rngs(config: EpisodeConfig) -> tuple[np.random.Generator, np.random.Generator]:
    """The planner and method generators of the episode's seeds (the same as an in-process episode's)."""
    from twin.episode.config import episode_seeds

    seeds = episode_seeds(config)
    return np.random.default_rng(seeds.planner), np.random.default_rng(seeds.method)


def map_spec(bounds: list[float] | None, start: Pose2D, resolution_m: float) -> GridSpec:
    from finder.mapping.grid import GridSpec

    if bounds is None:
        half = DEFAULT_MAP_SIZE_M / 2.0
        return GridSpec.from_bounds(start.x_m - half, start.y_m - half, start.x_m + half, start.y_m + half,
                                    resolution_m)
    x0, y0, x1, y1 = bounds
    if not (x1 > x0 and y1 > y0):
        raise ConfigError(f"--map-bounds must be X0 Y0 X1 Y1 with X1 > X0 and Y1 > Y0, got {bounds}")
    if not (x0 <= start.x_m <= x1 and y0 <= start.y_m <= y1):
        raise ConfigError(f"the robot starts at ({start.x_m:.2f}, {start.y_m:.2f}) in the odom frame, outside "
                          f"--map-bounds {bounds}")
    return GridSpec.from_bounds(x0, y0, x1, y1, resolution_m)


def robot_config(config: EpisodeConfig, args: argparse.Namespace) -> RosRobotConfig:
    """The robot door: ``--door``'s file (topics, timeouts, mount), the command line's address, mode and
    topic changes, and the episode's control period, drive limits and Kinect range (the method's own)."""
    from finder.ros.bridge import ROS2
    from finder.ros.robot_config import RosRobotConfig
    from finder.ros.topics import RosTopics
    from twin.config_files import load_config

    over_ros2 = args.robot == ROS2
    door = RosRobotConfig() if args.door is None else load_config(args.door, RosRobotConfig)
    if over_ros2 and door.topics == RosTopics():  # no topics of its own: a TurtleBot2 on ROS 2's names
        door = replace(door, topics=RosTopics.ros2_defaults())
    topics = door.topics
    if args.velocity_topic is not None or args.ros2 or over_ros2:
        topics = replace(topics, velocity=args.velocity_topic or topics.velocity,
                         ros2=topics.ros2 or args.ros2 or over_ros2)
    turtlebot = config.robot.turtlebot
    return replace(door, url=args.robot, lockstep=args.lockstep, connect_timeout_s=args.connect_timeout,
                   topics=topics, control_period_s=config.robot.sim.control_dt_s, limits=turtlebot.limits,
                   min_range_m=turtlebot.kinect.min_range_m, max_range_m=turtlebot.kinect.max_range_m)


def run(args: argparse.Namespace) -> int:
    from finder.method_config import method_spec
    from finder.ros.robot import RosRobot

    config = run_config(args)
    if method_spec(config.method.name).needs_oracle_waypoints:
        raise ConfigError(f"method {config.method.name!r} drives to ground-truth waypoints, which a robot cannot give")
    door = robot_config(config, args)  # checks the URL before loading anything
    perception = _perception(config)
    log, start_s, wall_start = RunLog(), None, time.perf_counter()
    try:
        with ExitStack() as stack:
            print(f"connecting to {door.url}{' (lockstep)' if door.lockstep else ''} ...", flush=True)
            robot = stack.enter_context(RosRobot(door))
            recorder = open_recorder(stack, args)
            start, start_s = robot.odometry().pose, robot.now_s()
            agent = _agent(config, robot, perception, map_spec(args.map_bounds, start, config.method.map_resolution_m))
            print(f"{config.method.name} searching for {', '.join(config.task.targets or ())} from "
                  f"({start.x_m:.2f}, {start.y_m:.2f}, {start.yaw_rad:.2f}) at t={start_s:.1f} s, "
                  f"{config.task.max_decision_steps} decision steps", flush=True)
            run_agent(agent, robot, config.task.max_decision_steps, log, recorder, config.method.name,
                      config.budget_s)
    except (FinderError, KeyboardInterrupt) as error:  # what was done so far is written, then the error
        log.error = "interrupted" if isinstance(error, KeyboardInterrupt) else str(error)
        raise
    finally:
        path = _write_log(args, config, log, start_s, time.perf_counter() - wall_start)
    end_s = log.steps[-1].stamp_s if log.steps else start_s or 0.0
    print(f"found {len(log.found)}/{len(config.task.targets or ())} ({', '.join(f.label for f in log.found) or 'none'})"
          f"; stop: {log.stop_reason}; {len(log.steps)} decisions, {end_s - (start_s or 0.0):.1f} s of robot time; "
          f"wrote {path}")
    return 0


@dataclass(frozen=True)
class Perception:
    """What the method perceives with, loaded before connecting (a model that fails to load fails first)."""

    detector: Detector
    scene_scorer: SceneScorer
    embedder: TextEmbedder


def _perception(config: EpisodeConfig) -> Perception:
    """The detector, scene scorer and text embedder as an in-process episode builds them (a real detector: the
    robot's frames carry no segmentation for the ground-truth camera to label)."""
    from finder.method_config import resolved
    from twin.episode.perception import episode_scene_scorer, real_detector
    from twin.episode.resources import text_embedder

    embedder = text_embedder(config.perception.text_embedder)
    detector = real_detector(config.perception)  # run_config refused the ground-truth camera's detectors
    scorer = episode_scene_scorer(config.perception.scene_scorer, embedder, resolved(config.method).scene_prompt)
    return Perception(detector, scorer, embedder)


def _agent(config: EpisodeConfig, robot: RosRobot, perception: Perception, spec: GridSpec) -> AgentLike:
    from finder.methods import build_method

    planner_rng, method_rng = episode_rngs(config)
    return build_method(config.method, robot=robot, detector=perception.detector,
                        scene_scorer=perception.scene_scorer, embedder=perception.embedder,
                        map_spec=spec, targets=config.task.targets or (), planner_rng=planner_rng,
                        method_rng=method_rng)


def run_agent(agent: AgentLike, robot: RosRobot, max_decision_steps: int, log: RunLog,
              recorder: Recorder | None = None, method: str | None = None, budget_s: float | None = None) -> None:
    """Step the agent to the budget (the loop of an episode in the twin, :func:`finder.agent.loop.step_agent`),
    reporting every target it declares found and, at the end, its status; ``log`` keeps what happened. In real
    time ``budget_s`` of robot time ends the run too: a method slower than the decision rate would otherwise
    still be stepping when the served twin's budget ends."""
    from finder.agent.loop import step_agent
    from finder.ros.bridge import RobotConnectionError, RobotTimeoutError
    from finder.types import StopReason
    from twin.recording.agent_step import record_agent_step

    began = time.perf_counter()

    def after_step() -> None:
        pose, command = robot.odometry().pose, robot.last_command
        log.steps.append(StepRecord(robot.now_s(), pose.x_m, pose.y_m, pose.yaw_rad, command.linear_mps,
                                    command.angular_radps, time.perf_counter() - began))
        if recorder is not None:
            if not recorder.has_camera_mount and robot.camera_mount is not None:
                recorder.set_camera_mount(robot.camera_mount)  # the robot's tf: a step's odometry is its end's
            record_agent_step(recorder, agent, robot.last_frame, log.steps[-1].stamp_s, pose)
        if len(log.steps) % PROGRESS_EVERY == 0:
            print(f"  step {len(log.steps)}/{max_decision_steps}: t={log.steps[-1].stamp_s:.1f} s, odom "
                  f"({pose.x_m:.2f}, {pose.y_m:.2f}, {pose.yaw_rad:.2f}), {len(agent.remaining)} to find",
                  flush=True)

    def declared(claim: FoundTarget) -> None:
        robot.report_found(claim.label, claim.stamp_s, claim.robot_pose)
        log.found.append(claim)
        print(f"  declared {claim.label} found at t={claim.stamp_s:.1f} s, ({claim.robot_pose.x_m:.2f}, "
              f"{claim.robot_pose.y_m:.2f})", flush=True)

    start_s = robot.now_s()

    def out_of_time() -> bool:  # real time: the robot's clock, not the method's steps, ends the budget
        return budget_s is not None and robot.now_s() - start_s >= budget_s - robot.control_period_s / 2.0

    try:
        stop_reason, steps = step_agent(agent, max_decision_steps, after_step, declared,
                                        None if robot.config.lockstep else out_of_time)
    except RobotTimeoutError:  # in real time the served budget can end mid-decision: the robot's clock stops
        ended = budget_s is not None and robot.now_s() - start_s >= budget_s - 2.0 * robot.control_period_s
        if robot.config.lockstep or not ended:
            raise
        stop_reason, steps = StopReason.BUDGET, len(log.steps)
    log.stop_reason = str(stop_reason)
    try:
        robot.report_status(True, stop_reason, [f.label for f in log.found], steps, method)
    except RobotConnectionError as error:  # the search is over: a robot that hung up first loses only this
        print(f"finder run: the end was not reported ({error})", flush=True)


def _write_log(args: argparse.Namespace, config: EpisodeConfig, log: RunLog, start_s: float | None,
               wall_time_s: float) -> Path:
    """``run.json``: the targets, the claims, the stop reason (or the error) and every decision step."""
    end_s = log.steps[-1].stamp_s if log.steps else start_s
    summary = {
        "robot": args.robot, "lockstep": bool(args.lockstep), "method": config.method.name,
        "detector": config.perception.detector, "world_seed": config.world.seed, "seed": config.task.seed,
        "targets": list(config.task.targets or ()), "found": [f.label for f in log.found],
        "found_at": [{"label": f.label, "stamp_s": f.stamp_s, "x_m": f.robot_pose.x_m, "y_m": f.robot_pose.y_m,
                      "yaw_rad": f.robot_pose.yaw_rad} for f in log.found],
        "stop_reason": log.stop_reason, "error": log.error, "decision_steps": len(log.steps),
        "max_decision_steps": config.task.max_decision_steps, "start_s": start_s, "sim_time_s": end_s,
        "elapsed_s": None if end_s is None or start_s is None else end_s - start_s, "wall_time_s": wall_time_s,
        "steps": [asdict(step) for step in log.steps],
    }
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / "run.json"
    path.write_text(json.dumps(summary, indent=1) + "\n")
    return path
