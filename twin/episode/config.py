"""The configuration of one episode, one frozen part per concern, every component's config inside it.

``EpisodeConfig`` = ``world`` (which house) + ``task`` (what to find, from where, the budget) +
``robot`` (simulation rates, the TurtleBot2's drive, Kinect and odometry noise, perception latency)
+ ``method`` (:class:`finder.method_config.MethodConfig`: agent, maps, navigator, planner, frontier
selector, tracker) + ``perception`` (detector, text embedder, scene scorer) + ``evaluation``
(success distance, whether to compute ``l``). YAML files
mirror it field for field (:mod:`twin.config_files`); ``override(config, {"task.seed": 3})`` changes
a value by its dotted path.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal, NamedTuple

import numpy as np

from finder.errors import ConfigError
from finder.footprint import TURTLEBOT2
from finder.method_config import MethodConfig
from finder.types import Pose2D
from finder.vocabulary import HM3D_TARGETS
from twin.episode.detector_names import DETECTOR_NAMES, REAL_DETECTORS, DetectorName
from twin.episode.resources import EmbedderName
from twin.sim.kinect_config import KinectConfig
from twin.sim.robot_config import TurtleBot2Config
from twin.sim.sim_config import SimConfig
from worlds.assets.catalog import AssetSource
from worlds.generator import GeneratorConfig
from worlds.presets import PRESETS


@dataclass(frozen=True)
class WorldConfig:
    """Which world: the generated house of ``seed``, or a world file (``file``, or the shipped ``preset``).

    ``seed`` also seeds the episode's random streams with ``task.seed``, whichever the world."""

    seed: int = 0  # the generated house
    generator: GeneratorConfig = field(default_factory=GeneratorConfig)
    preset: Literal["lab"] | None = None  # a shipped world file (worlds/presets/<preset>.json)
    file: str | None = None  # a world file (worlds.io format, e.g. from `finder world --from-ros-map`)
    assets: AssetSource = "primitive"  # "auto": real Sweet Home 3D furniture where installed (other world sizes)
    digest: str | None = None  # the world an episode dataset recorded (worlds.io.world_digest); checked when built
    real_asset_collision: Literal["box", "mesh"] = "mesh"  # a real model collides as its mesh (or its bounding box)

    def __post_init__(self) -> None:
        if self.preset is not None and self.file is not None:
            raise ConfigError("WorldConfig: give a preset or a world file, not both")
        if self.real_asset_collision not in ("box", "mesh"):
            raise ConfigError(f"WorldConfig.real_asset_collision: box or mesh, not {self.real_asset_collision!r}")
        if self.preset not in (None, *PRESETS):
            raise ConfigError(f"WorldConfig.preset: unknown preset {self.preset!r}; presets: {', '.join(PRESETS)}")

    @property
    def name(self) -> str:
        """How episodes name the world: ``w<seed>`` for a generated house, else the file's stem."""
        if self.file is not None:
            return Path(self.file).stem
        return self.preset or f"w{self.seed}"


@dataclass(frozen=True)
class TaskConfig:
    seed: int = 0  # start pose, target draw, sensor and detector noise
    n_targets: int = 3
    targets: tuple[str, ...] | None = None  # None: n_targets drawn from target_pool; given: n_targets is unused
    target_pool: tuple[str, ...] | None = HM3D_TARGETS  # None: any category present in the world
    start: Pose2D | None = None  # None: drawn from the free space of the world (seeded)
    start_clearance_m: float = TURTLEBOT2.start_clearance_m  # 0.35 m: room to turn at the start
    # 1000 steps of 0.4 s = 400 s at <= 0.3 m/s: at most 120 m, the travel of Habitat's 500 actions of
    # 0.25 m (125 m), the paper's budget. See ``budget_s``; paired_table.py reports SR at smaller budgets too.
    max_decision_steps: int = 1000

    def __post_init__(self) -> None:
        if self.n_targets < 1 or self.max_decision_steps < 1:
            raise ConfigError("TaskConfig.n_targets and max_decision_steps must be >= 1")


@dataclass(frozen=True)
class RobotConfig:
    sim: SimConfig = field(default_factory=lambda: SimConfig(renderer="tiny"))
    turtlebot: TurtleBot2Config = field(
        default_factory=lambda: TurtleBot2Config(kinect=KinectConfig(width_px=320, height_px=240))
    )
    perception_latency_s: float = 0.0  # frames reach the method this late (e.g. 0.4 s from a remote GPU)

    def __post_init__(self) -> None:
        if not 0.0 <= self.perception_latency_s < 10.0:
            raise ConfigError(f"RobotConfig.perception_latency_s must be in [0, 10) s: {self.perception_latency_s}")


SCENE_SCORERS = ("caption", "image")


def perception_settings(detector: str) -> dict[str, str]:
    """What a detector brings with it, as dotted config changes: a real one reads pixels, so it needs real
    furniture and the EGL renderer (a detector finds more on EGL's frames than on TinyRenderer's, see
    docs/perception.md; where the plugin does not load, the episode is an error rather than a silently
    different benchmark); the calibrated camera was fitted on such houses."""
    if detector in REAL_DETECTORS:
        return {"world.assets": "sh3d", "robot.sim.renderer": "egl"}
    if detector == "calibrated":
        return {"world.assets": "sh3d"}
    return {}


@dataclass(frozen=True)
class PerceptionConfig:
    """``detector``: the ground-truth camera (``perfect``, ``moderate``, ``calibrated``) or a real detector on
    the rendered pixels (``ssd``, shipped; ``yolo``, a COCO YOLO ONNX export the user gives as ``yolo_weights``:
    run with YOLO11n; the paper's YOLOv7 needs an export with the same raw head); ``scene_scorer``:
    ``caption`` (object-level: a caption of the detections) or ``image`` (image-level: the frame's ImageNet
    labels); see :mod:`twin.episode.perception`."""

    detector: DetectorName = "perfect"
    ssd_score_threshold: float = 0.5
    yolo_weights: str | None = None  # a local .onnx file; nothing is downloaded
    yolo_score_threshold: float = 0.5
    text_embedder: EmbedderName = "minilm"
    scene_scorer: Literal["caption", "image"] = "caption"

    def __post_init__(self) -> None:
        if self.detector not in DETECTOR_NAMES:
            raise ConfigError(f"PerceptionConfig.detector must be one of {', '.join(DETECTOR_NAMES)}, "
                              f"got {self.detector!r}")
        if self.scene_scorer not in SCENE_SCORERS:
            raise ConfigError(f"PerceptionConfig.scene_scorer must be caption or image, got {self.scene_scorer!r}")
        for name in ("ssd_score_threshold", "yolo_score_threshold"):
            if not 0.0 < getattr(self, name) <= 1.0:
                raise ConfigError(f"PerceptionConfig.{name} must be in (0, 1], got {getattr(self, name)}")
        if (self.detector == "yolo") != bool(self.yolo_weights):
            raise ConfigError("detector 'yolo' needs perception.yolo_weights (--detector-weights), and only it takes "
                              "them: a local COCO YOLO ONNX export; nothing is downloaded")


@dataclass(frozen=True)
class EvaluationConfig:
    """The evaluator's map (reachability, starts, l of MSPL) is the ground truth inflated as the method's
    planner inflates its own (``method.navigator.costmap``), so a target it calls reachable is one the
    navigator can reach: there is no second radius to keep in step."""

    success_distance_m: float = 1.0  # Habitat ObjectNav
    compute_optimal: bool = True

    def __post_init__(self) -> None:
        if not self.success_distance_m > 0.0:
            raise ConfigError("EvaluationConfig.success_distance_m must be > 0")


@dataclass(frozen=True)
class EpisodeConfig:
    world: WorldConfig = field(default_factory=WorldConfig)
    task: TaskConfig = field(default_factory=TaskConfig)
    robot: RobotConfig = field(default_factory=RobotConfig)
    method: MethodConfig = field(default_factory=MethodConfig)
    perception: PerceptionConfig = field(default_factory=PerceptionConfig)
    evaluation: EvaluationConfig = field(default_factory=EvaluationConfig)

    @property
    def episode_id(self) -> str:
        """The id the benchmark gives an episode: world, episode seed and number of targets."""
        k = self.task.n_targets if self.task.targets is None else len(self.task.targets)
        return f"{self.world.name}-e{self.task.seed:03d}-k{k}"

    @property
    def budget_s(self) -> float:
        """The decision-step budget in simulated seconds (decisions run at ``method.agent.decision_hz``)."""
        return self.task.max_decision_steps / self.method.agent.decision_hz


class EpisodeSeeds(NamedTuple):
    """The episode's independent random streams, ``SeedSequence([world.seed, task.seed]).spawn(6)`` in this
    order: an in-process episode and ``finder run`` on a robot draw the method's streams alike."""

    start: np.random.SeedSequence
    target: np.random.SeedSequence
    robot: np.random.SeedSequence
    camera: np.random.SeedSequence
    planner: np.random.SeedSequence
    method: np.random.SeedSequence


def episode_seeds(config: EpisodeConfig) -> EpisodeSeeds:
    return EpisodeSeeds(*np.random.SeedSequence([config.world.seed, config.task.seed]).spawn(len(EpisodeSeeds._fields)))
