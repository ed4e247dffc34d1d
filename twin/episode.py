"""One Finder episode in the twin: world, robot, GT semantic camera, agent, metrics -> an EpisodeResult row.

Evaluator-only truth (the true pose, instance footprints) is used here and only here: to judge a
target the agent declares found (the true pose within ``success_distance_m`` of an instance's
footprint), for the true path length and for the optimal length ``l`` of MSPL.
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from finder.agent import AgentConfig, FinderAgent
from finder.agent_frontiers import FrontierScorer, FrontierSelector, NearestFrontierScorer, UnifiedValueScorer
from finder.agent_nav import PursuitNavigator
from finder.errors import ConfigError
from finder.mapping.grid import GridSpec
from finder.mapping.maps import FinderMaps, FinderMapsConfig
from finder.perception.scene_scorer import CaptionSceneScorer
from finder.perception.text_embedders import HashingEmbedder
from finder.planning.costmap import Costmap, CostmapConfig, build_costmap
from finder.types import Detection, Pose2D, RgbdFrame
from twin.episode_metrics import footprint_distance_m, goal_region, optimal_length_m
from twin.kinect import KinectConfig
from twin.rendering import RendererChoice
from twin.robot import TurtleBot2, TurtleBot2Config
from twin.semantic_camera import SemanticCamera, SemanticCameraConfig
from twin.sim import SimConfig, Simulation
from worlds.generator import GeneratorConfig, generate_world
from worlds.model import World
from worlds.occupancy import ground_truth_grid

ScorerName = Literal["unified", "nearest"]


@dataclass(frozen=True)
class EpisodeConfig:
    world_seed: int = 0
    seed: int = 0  # start pose, target draw, sensor and detector noise
    n_targets: int = 3
    targets: tuple[str, ...] | None = None  # None: drawn from the world's categories
    max_decision_steps: int = 500
    success_distance_m: float = 1.0
    detector: Literal["perfect", "moderate"] = "perfect"
    frontier_scorer: ScorerName = "unified"
    kinect: KinectConfig = field(default_factory=lambda: KinectConfig(width_px=320, height_px=240))
    renderer: RendererChoice = "tiny"
    generator: GeneratorConfig = field(default_factory=GeneratorConfig)
    agent: AgentConfig = field(default_factory=AgentConfig)
    maps: FinderMapsConfig = field(default_factory=FinderMapsConfig)
    robot_radius_m: float = 0.22  # ground-truth inflation for start sampling and l
    start_clearance_m: float = 0.35
    compute_optimal: bool = True

    def __post_init__(self) -> None:
        if self.n_targets < 1 or self.max_decision_steps < 1:
            raise ConfigError("EpisodeConfig.n_targets and max_decision_steps must be >= 1")


@dataclass(frozen=True)
class EpisodeResult:
    world_seed: int
    seed: int
    method: str
    targets: tuple[str, ...]
    found: tuple[str, ...]  # declared found by the agent and confirmed by the evaluator
    false_claims: tuple[str, ...]  # declared found but not within the success distance
    success: bool
    progress: float
    path_length_m: float
    optimal_length_m: float | None
    mspl: float | None  # S * l / max(p, l) of this episode
    ppl: float | None  # progress * l / max(p, l)
    decision_steps: int
    stop_reason: str  # "all_found" | "no_frontier" | "budget"
    sim_time_s: float
    wall_time_s: float


@dataclass(frozen=True)
class EpisodeTrace:
    """What the demo draws: the world, the true path and the agent's final maps (not part of the row)."""

    world: World
    start: Pose2D
    true_path: tuple[Pose2D, ...]
    found_at: tuple[tuple[str, Pose2D], ...]
    maps: FinderMaps
    agent: FinderAgent


class _EvaluatedRobot:
    """The TurtleBot2 as the agent sees it (Robot Protocol), recording truth on the side."""

    def __init__(self, robot: TurtleBot2) -> None:
        self._robot = robot
        self.true_path: list[Pose2D] = [robot.ground_truth_pose()]
        self.capture_pose = self.true_path[0]
        self.last_frame: RgbdFrame | None = None
        self.last_body_ids: np.ndarray | None = None

    def __getattr__(self, name: str) -> object:  # control_period_s, limits, intrinsics, odometry, ...
        return getattr(self._robot, name)

    @property
    def control_period_s(self) -> float:
        return self._robot.control_period_s

    def capture(self) -> RgbdFrame:
        capture = self._robot.capture_with_truth()
        self.last_frame, self.last_body_ids = capture.frame, capture.body_ids
        self.capture_pose = self._robot.ground_truth_pose()
        return capture.frame

    def tick(self) -> None:
        self._robot.tick()
        self.true_path.append(self._robot.ground_truth_pose())


class _GroundTruthDetector:
    """Detector Protocol over the GT semantic camera: reads the segmentation of the frame just captured."""

    def __init__(self, robot: _EvaluatedRobot, camera: SemanticCamera) -> None:
        self._robot = robot
        self._camera = camera

    def detect(self, frame: RgbdFrame) -> list[Detection]:
        if frame is not self._robot.last_frame or self._robot.last_body_ids is None:
            raise ConfigError("the GT detector can only label the frame the robot captured last")
        return self._camera.detect(frame, self._robot.last_body_ids)


def _scorer(name: ScorerName) -> FrontierScorer:
    return UnifiedValueScorer() if name == "unified" else NearestFrontierScorer()


def _free_start(costmap: Costmap, clearance_m: float, rng: np.random.Generator) -> tuple[int, int]:
    from scipy import ndimage

    ok = ~costmap.blocked & (costmap.clearance_m >= clearance_m)
    labels, n = ndimage.label(ok)
    if n == 0:
        raise ConfigError("the world has no free start cell")
    biggest = int(np.argmax(np.bincount(labels.ravel())[1:])) + 1
    rows, cols = np.nonzero(labels == biggest)
    k = int(rng.integers(rows.size))
    return int(rows[k]), int(cols[k])


def _draw_targets(world: World, config: EpisodeConfig, reachable: dict[str, list[int]],
                  rng: np.random.Generator) -> tuple[str, ...]:  # fmt: skip
    if config.targets is not None:
        missing = [t for t in config.targets if not reachable.get(t)]
        if missing:
            raise ConfigError(f"targets {missing} have no reachable instance in world {config.world_seed}")
        return config.targets
    names = sorted(c for c, idx in reachable.items() if idx)
    if len(names) < config.n_targets:
        raise ConfigError(f"world {config.world_seed} has only {len(names)} reachable categories")
    picks = rng.choice(len(names), size=config.n_targets, replace=False)
    return tuple(names[int(i)] for i in picks)


def run_episode(config: EpisodeConfig) -> EpisodeResult:
    return run_episode_traced(config)[0]


def run_episode_traced(config: EpisodeConfig) -> tuple[EpisodeResult, EpisodeTrace]:
    from twin.episode_spawn import spawn_world_boxes

    wall_start = time.perf_counter()
    world = generate_world(config.world_seed, config.generator)
    start_seq, target_seq, robot_seq, camera_seq = np.random.SeedSequence([config.world_seed, config.seed]).spawn(4)
    truth = ground_truth_grid(world)
    costmap = build_costmap(truth, CostmapConfig(inflation_radius_m=config.robot_radius_m))
    start_rng = np.random.default_rng(start_seq)
    start_rc = _free_start(costmap, config.start_clearance_m, start_rng)
    sx, sy = truth.spec.cell_to_world(*start_rc)
    start = Pose2D(float(sx), float(sy), float(start_rng.uniform(-math.pi, math.pi)))
    from finder.planning.geodesic import geodesic_distance_field_m

    reach = geodesic_distance_field_m(costmap, start_rc)
    regions = {i: goal_region(costmap, o, config.success_distance_m) for i, o in enumerate(world.objects)}
    reachable: dict[str, list[int]] = {}
    for i, obj in enumerate(world.objects):
        if np.isfinite(reach[regions[i]]).any():
            reachable.setdefault(obj.category, []).append(i)
    targets = _draw_targets(world, config, reachable, np.random.default_rng(target_seq))
    optimal = None
    if config.compute_optimal:
        optimal = optimal_length_m(costmap, start_rc, [[regions[i] for i in reachable[t]] for t in targets])

    sim_config = SimConfig(renderer=config.renderer)
    with Simulation(sim_config) as sim:
        spawned = spawn_world_boxes(sim, world)
        robot_rng = np.random.default_rng(robot_seq)
        tb = TurtleBot2(sim, robot_rng, start, TurtleBot2Config(kinect=config.kinect), frozenset({spawned.floor_id}))
        robot = _EvaluatedRobot(tb)
        cam_cfg = SemanticCameraConfig.perfect() if config.detector == "perfect" else SemanticCameraConfig.moderate()
        camera = SemanticCamera(spawned.body_to_object, np.random.default_rng(camera_seq), cam_cfg)
        embedder = HashingEmbedder()
        x0, y0, x1, y1 = world.bounds
        spec = GridSpec.from_bounds(x0 - 1.0, y0 - 1.0, x1 + 1.0, y1 + 1.0, 0.05)  # the map size is configured
        maps = FinderMaps(spec, embedder, targets, config.maps)
        agent = FinderAgent(
            robot, _GroundTruthDetector(robot, camera), CaptionSceneScorer(embedder), maps, PursuitNavigator(),  # type: ignore[arg-type]
            FrontierSelector(_scorer(config.frontier_scorer)), targets, config.agent,
        )  # fmt: skip
        found: list[str] = []
        false_claims: list[str] = []
        found_at: list[tuple[str, Pose2D]] = []
        stop_reason, steps = "budget", 0
        while steps < config.max_decision_steps:
            status = agent.step()
            steps += 1
            for label in status.found_now:
                pose = robot.capture_pose
                d = min(float(footprint_distance_m(world.objects[i], pose.x_m, pose.y_m)) for i in reachable[label])
                (found if d <= config.success_distance_m else false_claims).append(label)
                found_at.append((label, pose))
            if status.done:
                stop_reason = status.stop_reason.value if status.stop_reason else "done"
                break
        sim_time = sim.time_s
    path = robot.true_path
    length = float(sum(a.distance_to(b) for a, b in itertools.pairwise(path)))
    success = len(found) == len(targets)
    progress = len(found) / len(targets)
    ratio = None if optimal is None or not math.isfinite(optimal) else optimal / max(length, optimal, 1e-9)
    result = EpisodeResult(
        config.world_seed, config.seed, config.frontier_scorer, targets, tuple(found), tuple(false_claims),
        success, progress, length, optimal, None if ratio is None else float(success) * ratio,
        None if ratio is None else progress * ratio, steps, stop_reason, sim_time, time.perf_counter() - wall_start,
    )  # fmt: skip
    trace = EpisodeTrace(world, start, tuple(path), tuple(found_at), maps, agent)
    return result, trace
