"""One episode in the twin: scene, simulator, robot, method and evaluator -> one results row.

The method sees only the Robot Protocol (:class:`twin.episode.evaluated_robot.EvaluatedRobot`).
The truth of the episode (the true pose, the segmentation, instance footprints) is used here and
only here, through :mod:`twin.evaluation`: to judge each target the method declares found, for the
true path length, and for the optimal route ``l`` of MSPL.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from contextlib import ExitStack
from dataclasses import dataclass
from os import PathLike
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from finder.agent.loop import step_agent
from finder.agent.state import FoundTarget
from finder.errors import FinderError
from finder.mapping.grid import GridSpec
from finder.mapping.maps import FinderMaps
from finder.method_config import method_spec, resolved
from finder.methods import AgentLike, OracleInputs, build_method
from finder.types import Pose2D, RgbdFrame, StopReason
from twin.episode.config import EpisodeConfig
from twin.episode.evaluated_robot import DeliveredFrames, EpisodeTruth, EvaluatedRobot
from twin.episode.perception import episode_detector, episode_scene_scorer
from twin.episode.resources import text_embedder
from twin.episode.scene import EpisodeScene, build_scene, spawn_scene
from twin.evaluation.found import FoundJudge
from twin.evaluation.metrics import path_length_m, ppl, progress, spl
from twin.evaluation.route import optimal_route
from twin.evaluation.row import EpisodeRow
from twin.recording.agent_step import record_agent_step
from twin.sim.simulation import Simulation
from worlds.model import World

if TYPE_CHECKING:
    from twin.recording.recorder import Recorder
    from twin.sim.robot import TurtleBot2

ORACLE_APPROACH_MARGIN_M = 0.4  # navigator goal tolerance (0.25 m) + cell rounding + margin


@dataclass(frozen=True)
class EpisodeTrace:
    """What the demo draws: the world, the true path and the agent's final maps (not part of the row)."""

    world: World
    start: Pose2D
    true_path: tuple[Pose2D, ...]
    found_at: tuple[tuple[str, Pose2D], ...]
    maps: FinderMaps | None  # None for an oracle planning on the ground-truth grid
    agent: AgentLike


def run_episode(config: EpisodeConfig, recording: Path | Recorder | None = None) -> EpisodeRow:
    return run_episode_traced(config, recording)[0]


StepObserver = Callable[["AgentLike", "RgbdFrame | None"], None]


def run_episode_traced(
    config: EpisodeConfig, recording: Path | Recorder | None = None, observer: StepObserver | None = None
) -> tuple[EpisodeRow, EpisodeTrace]:
    """One episode; with ``recording``, every decision step and the row also go to an MCAP file (a path,
    needs the ``record`` extra) or to a recorder (an MCAP, a live one or both; the caller closes it);
    ``observer`` is called after every decision step with the agent and the frame it last saw."""
    wall_start = time.perf_counter()
    scene = build_scene(config)
    oracle = None
    if method_spec(config.method.name).needs_oracle_waypoints:
        # Approach points well inside the success region: the navigator stops within its tolerance.
        oracle = OracleInputs(_oracle_waypoints(scene, config.evaluation.success_distance_m), scene.truth)

    with Simulation(config.robot.sim) as sim:
        spawned = spawn_scene(sim, scene, config)
        truth, frames = EpisodeTruth(spawned.robot), DeliveredFrames()
        robot = EvaluatedRobot(spawned.robot, truth, frames, config.robot.perception_latency_s)
        embedder = text_embedder(config.perception.text_embedder)
        agent = build_method(
            config.method, robot=robot, detector=episode_detector(config.perception, frames, spawned.camera),
            scene_scorer=episode_scene_scorer(config.perception.scene_scorer, embedder,
                                             resolved(config.method).scene_prompt),
            embedder=embedder,
            map_spec=_map_spec(scene.world, config.method.map_resolution_m), targets=scene.targets,
            planner_rng=np.random.default_rng(scene.planner_seed), method_rng=np.random.default_rng(scene.method_seed),
            oracle=oracle,
        )
        with ExitStack() as stack:
            recorder = _open_recorder(stack, recording)
            if recorder is not None and not recorder.has_camera_mount:  # a step ends away from its frame
                recorder.set_camera_mount(spawned.robot.T_footprint_optical)
            hooks = [] if recorder is None else [_recording_hook(recorder, agent, robot, truth, frames)]
            if observer is not None:
                hooks.append(lambda: observer(agent, frames.last_frame))

            def after_step() -> None:
                for hook in hooks:
                    hook()

            outcome = _run_agent(agent, truth, scene.judge, config.task.max_decision_steps, after_step)
            row = episode_row(config, scene, outcome, truth.true_path, sim.time_s,
                              time.perf_counter() - wall_start, spawned.robot)
            if recorder is not None:
                recorder.record_metrics(row, robot.now_s())
    trace = EpisodeTrace(scene.world, scene.start, tuple(truth.true_path), outcome.found_at, agent.maps, agent)
    return row, trace


MAP_MARGIN_M = 1.0


def agent_map_bounds(world: World) -> tuple[float, float, float, float]:
    """The agent's map extent (x0, y0, x1, y1): the house's bounds and a metre of margin (a deployment
    sets its map's extent; ``finder serve`` prints these for ``finder run --map-bounds``)."""
    x0, y0, x1, y1 = world.bounds
    return x0 - MAP_MARGIN_M, y0 - MAP_MARGIN_M, x1 + MAP_MARGIN_M, y1 + MAP_MARGIN_M


def _map_spec(world: World, resolution_m: float) -> GridSpec:
    return GridSpec.from_bounds(*agent_map_bounds(world), resolution_m)


def _oracle_waypoints(scene: EpisodeScene, success_distance_m: float) -> tuple[tuple[str, tuple[float, float]], ...]:
    """Approach points well inside the success region (the navigator stops within its tolerance);
    where an instance is reachable only near the region's rim, the rim itself."""
    start = (scene.start.x_m, scene.start.y_m)
    inner_m = success_distance_m - ORACLE_APPROACH_MARGIN_M
    try:
        return optimal_route(scene.world, scene.costmap, start, scene.targets, inner_m).waypoints
    except FinderError:
        return optimal_route(scene.world, scene.costmap, start, scene.targets, success_distance_m).waypoints


@dataclass(frozen=True)
class EpisodeOutcome:
    """What the episode loop saw: the evaluator's verdicts on the method's claims, and why it ended."""

    found: tuple[str, ...]
    false_claims: tuple[str, ...]
    found_at: tuple[tuple[str, Pose2D], ...]  # every claim, with the true pose where it was made
    stop_reason: StopReason
    decision_steps: int


def _run_agent(
    agent: AgentLike, truth: EpisodeTruth, judge: FoundJudge, max_decision_steps: int,
    after_step: Callable[[], None],
) -> EpisodeOutcome:
    """Step the agent to the budget; the evaluator judges every target it declares found."""
    found: list[str] = []
    false_claims: list[str] = []
    found_at: list[tuple[str, Pose2D]] = []

    def judged(claim: FoundTarget) -> None:
        pose = truth.true_pose_at(claim.stamp_s)
        (found if judge.is_found(claim.label, pose) else false_claims).append(claim.label)
        found_at.append((claim.label, pose))

    stop_reason, steps = step_agent(agent, max_decision_steps, after_step, judged)
    return EpisodeOutcome(tuple(found), tuple(false_claims), tuple(found_at), stop_reason, steps)


def episode_row(
    config: EpisodeConfig, scene: EpisodeScene, outcome: EpisodeOutcome, path: Sequence[Pose2D], sim_time_s: float,
    wall_time_s: float, body: TurtleBot2 | None = None,
) -> EpisodeRow:
    """The results row: the evaluator's metrics (:mod:`twin.evaluation.metrics`) of the outcome."""
    k, n_found = len(scene.targets), len(outcome.found)
    length = path_length_m(path)
    success = n_found == k
    optimal = scene.route.length_m if scene.route is not None else math.nan
    mspl = spl(success, optimal, length) if math.isfinite(optimal) else (math.nan if success else 0.0)
    found_optimal = optimal if success else scene.route_length_m(outcome.found)
    ppl_value = ppl(n_found, k, found_optimal, length) if math.isfinite(found_optimal) or n_found == 0 else math.nan
    return EpisodeRow(
        episode_id=config.episode_id, method=config.method.name, success=success, progress=progress(n_found, k),
        mspl=mspl, ppl=ppl_value, path_length_m=length, optimal_length_m=optimal,
        decision_steps=outcome.decision_steps, sim_time_s=sim_time_s, wall_time_s=wall_time_s, error=None,
        num_targets=k, targets=scene.targets, found=outcome.found, false_claims=outcome.false_claims,
        stop_reason=outcome.stop_reason, world_seed=config.world.seed, seed=config.task.seed,
        contacts=body.contacts if body else 0, contact_s=body.contact_ticks * body.control_period_s if body else 0.0,
    )


def _open_recorder(stack: ExitStack, recording: Path | Recorder | None) -> Recorder | None:
    """A path: an MCAP recorder closed with ``stack`` (so a crash mid-episode still leaves a readable file);
    a recorder: itself, left open for its owner."""
    if recording is None or not isinstance(recording, str | PathLike):
        return recording
    from twin.recording.mcap_writer import McapRecorder

    return stack.enter_context(McapRecorder(recording))


def _recording_hook(
    recorder: Recorder, agent: AgentLike, robot: EvaluatedRobot, truth: EpisodeTruth, frames: DeliveredFrames
) -> Callable[[], None]:
    """A per-decision-step callback writing the step to the recording."""

    def after_step() -> None:
        record_agent_step(recorder, agent, frames.last_frame, robot.now_s(), robot.odometry().pose,
                          truth.true_path[-1])

    return after_step
