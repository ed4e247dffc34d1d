"""A Gymnasium environment of the multi-object search task in the twin: ``twin/FinderSearch-v0``.

``gymnasium.make("twin/FinderSearch-v0")`` works once this module is imported (it registers the
id on import through ``register_envs``), or in one call as
``gymnasium.make("twin.gym.env:twin/FinderSearch-v0")``. Gymnasium 1.x has no entry-point plugin
discovery any more (``load_plugin_envs`` went in 1.0), so there is nothing to hook in the package
metadata.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any, SupportsFloat

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.error import ResetNeeded

from finder.errors import ConfigError
from finder.types import Detection, VelocityCommand
from finder.vocabulary import VOCABULARY
from twin.config_files import override
from twin.episode.config import EpisodeConfig
from twin.gym.run import ObsDict, SearchRun
from worlds.io import load_world

ENV_ID = "twin/FinderSearch-v0"
RESET_OPTIONS = ("world_seed", "n_targets", "world_file")
_CATEGORY_INDEX = MappingProxyType({c.name: i for i, c in enumerate(VOCABULARY)})  # read-only


@dataclass(frozen=True)
class RewardWeights:
    """Weights of the reward terms (see ``FinderSearchEnv``)."""

    found: float = 1.0  # per target found
    shaping_per_m: float = 0.1  # per metre of geodesic progress toward the nearest remaining goal region
    step_cost: float = 0.001  # per env step
    bump: float = 0.02  # per env step with the bumper pressed at any control tick


@dataclass(frozen=True)
class FinderSearchEnvConfig:
    episode: EpisodeConfig = field(default_factory=EpisodeConfig)  # world, seeds, targets, Kinect, renderer
    ticks_per_step: int = 4  # control ticks per env step: 4 at 10 Hz control = 2.5 Hz decisions
    reward: RewardWeights = field(default_factory=RewardWeights)
    min_visible_px: int = 1  # segmentation pixels of an instance for it to count as seen
    # Add the observation "labels": the episode's detector (episode.perception.detector: the ground-truth
    # camera, or a real detector on the pixels: ssd, yolo) painted per pixel. Off by default: it costs the
    # detector every step.
    label_observation: bool = False

    def __post_init__(self) -> None:
        if self.ticks_per_step < 1 or self.min_visible_px < 1:
            raise ConfigError("FinderSearchEnvConfig: ticks_per_step and min_visible_px must be >= 1")
        unknown = [t for t in self.episode.task.targets or () if t not in _CATEGORY_INDEX]
        if unknown:
            raise ConfigError(f"FinderSearchEnvConfig: targets {unknown} are not vocabulary categories")


def _world_file_option(value: Any) -> str | None:
    """The ``world_file`` reset option: a readable world file (checked here, before the reset changes
    anything), or None for the generated house."""
    if value is None:
        return None
    if not isinstance(value, str | Path):
        raise ConfigError(f"reset option 'world_file' must be a path, got {value!r}")
    load_world(Path(value))  # a bad file: WorldFileError naming the field
    return str(Path(value).resolve())


def label_image(detections: Sequence[Detection], shape: tuple[int, ...]) -> np.ndarray:
    """Per pixel the vocabulary index of the best-scoring detection whose mask holds it, -1 where none."""
    out = np.full(shape[:2], -1, dtype=np.int16)
    for det in sorted(detections, key=lambda d: d.score):  # the best paints last
        index = _CATEGORY_INDEX.get(det.label)
        if index is not None:
            out[np.asarray(det.mask, dtype=bool)] = index
    return out


class FinderSearchEnv(gymnasium.Env[ObsDict, np.ndarray]):
    """Find every target category of a seeded furnished house with a TurtleBot2 and its Kinect.

    Observation (Dict): ``rgb`` uint8 (H, W, 3); ``depth`` float32 (H, W) metres, 0 = invalid;
    ``odometry`` float32 (x, y, yaw) of the wheel odometry in the odom frame (it drifts from the
    truth); ``remaining`` MultiBinary over ``finder.vocabulary.VOCABULARY``, 1 for each target still
    to find; with ``config.label_observation``, ``labels`` int16 (H, W): the index in ``VOCABULARY`` of
    the label the episode's detector (``episode.perception.detector``) gave each pixel's mask, -1 where
    none (a higher-scoring detection paints over a lower one). Action: Box float32 [linear m/s, angular
    rad/s] within the drive limits, held for ``ticks_per_step`` control ticks (with the robot's
    acceleration limits).

    A target is found when the true robot pose is within ``success_distance_m`` of the footprint of
    one of its instances AND that instance is visible (>= ``min_visible_px`` pixels) in the
    segmentation of the frame captured at the end of the step. Found is judged at every step (not at
    reset). Reward of a step, with ``w = config.reward``::

        w.found * (targets found this step)
        + w.shaping_per_m * (d_prev - d_now)     # potential-based shaping
        - w.step_cost
        - w.bump * (1 if the bumper was pressed at any tick of the step)

    where ``d`` is the ground-truth geodesic distance (8-connected, inflated GT costmap) from the
    true position to the nearest goal region (cells within the success distance of an instance's
    footprint) of the targets remaining at the START of the step; after a find, ``d_prev`` is
    re-measured against the new remaining set, so finding a target never costs shaping. The
    shaping term is 0 when a distance is not finite.

    ``terminated`` when every target is found; ``truncated`` at the episode's budget
    (``task.max_decision_steps``, one env step each). ``info``: progress, found, remaining, targets,
    path_length_m (true), success, optimal_length_m (l of MSPL, None when ``compute_optimal`` is off),
    bumps (steps with a bump), sim_time_s, goal_distance_m, world (its name), world_seed, episode_seed.

    ``reset(seed=s)`` runs episode seed ``s`` (the ``seed`` of ``EpisodeConfig``) in world
    ``config.episode.world.seed``; without a seed the episode seed is drawn from ``np_random``,
    itself seeded from ``config.episode.task.seed`` at construction, so a fresh env is reproducible too.
    ``options`` may override ``world_seed``, ``n_targets`` and ``world_file`` (a world JSON, e.g. your
    building from ``finder world --from-ros-map``; ``None`` goes back to the generated house) for that reset.
    """

    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 2.5}  # noqa: RUF012 (Gymnasium API)

    def __init__(self, config: FinderSearchEnvConfig | None = None, render_mode: str | None = None) -> None:
        self.config = config or FinderSearchEnvConfig()
        if render_mode not in (None, "rgb_array"):
            raise ConfigError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.render_mode = render_mode
        robot = self.config.episode.robot
        self.metadata = {"render_modes": ["rgb_array"], "render_fps": robot.sim.control_hz / self.config.ticks_per_step}
        kinect, limits = robot.turtlebot.kinect, robot.turtlebot.limits
        h, w = kinect.height_px, kinect.width_px
        self.observation_space = spaces.Dict(  # type: ignore[assignment]
            {
                "rgb": spaces.Box(0, 255, (h, w, 3), np.uint8),
                "depth": spaces.Box(0.0, kinect.clip_far_m, (h, w), np.float32),
                "odometry": spaces.Box(
                    np.array([-np.inf, -np.inf, -math.pi], np.float32), np.array([np.inf, np.inf, math.pi], np.float32)
                ),
                "remaining": spaces.MultiBinary(len(VOCABULARY)),
                **({"labels": spaces.Box(-1, len(VOCABULARY) - 1, (h, w), np.int16)}
                   if self.config.label_observation else {}),
            }
        )
        high = np.array([limits.max_linear_mps, limits.max_angular_radps], np.float32)
        self._high = high
        self.action_space = spaces.Box(-high, high, dtype=np.float32)
        self._np_random, _ = gymnasium.utils.seeding.np_random(self.config.episode.task.seed)
        self._run: SearchRun | None = None

    # -- Gymnasium API ------------------------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[ObsDict, dict[str, Any]]:
        episode = self._episode_config(options)  # bad options fail before anything changes
        super().reset(seed=seed)
        episode_seed = seed if seed is not None else int(self.np_random.integers(2**31))
        run = SearchRun.start(override(episode, {"task.seed": episode_seed}), self.config.ticks_per_step,
                              self.config.min_visible_px, self.config.label_observation)
        self.close()
        self._run = run
        return self._observation(run), self._info(run)

    def step(self, action: np.ndarray) -> tuple[ObsDict, SupportsFloat, bool, bool, dict[str, Any]]:
        run = self._require_run()
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        if a.shape != (2,) or not np.all(np.isfinite(a)):
            raise ConfigError(f"action must be 2 finite numbers [linear m/s, angular rad/s], got {action!r}")
        a = np.clip(a, -self._high, self._high)
        outcome = run.advance(VelocityCommand(float(a[0]), float(a[1])))
        w = self.config.reward
        progress_m = outcome.distance_before_m - outcome.distance_after_m
        shaping = w.shaping_per_m * progress_m if math.isfinite(progress_m) else 0.0
        reward = w.found * len(outcome.found_now) + shaping - w.step_cost - w.bump * float(outcome.bumped)
        terminated = not run.remaining
        truncated = not terminated and run.steps >= self.config.episode.task.max_decision_steps
        return self._observation(run), float(reward), terminated, truncated, self._info(run)

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gymnasium.logger.warn("render() called with render_mode=None: pass render_mode='rgb_array'")
            return None
        return self._require_run().capture.frame.rgb.copy()

    def close(self) -> None:
        """Disconnect the simulator of the current episode; safe to call more than once."""
        if self._run is not None:
            self._run.close()
            self._run = None

    @property
    def ground_truth(self) -> SearchRun | None:
        """The evaluator's state of the current episode (true pose, goal distances): for tests and experts only."""
        return self._run

    # -- internals ----------------------------------------------------------------------------
    def _episode_config(self, options: dict[str, Any] | None) -> EpisodeConfig:
        episode = self.config.episode
        if not options:
            return episode
        unknown = sorted(set(options) - set(RESET_OPTIONS))
        if unknown:
            raise ConfigError(f"unknown reset options {unknown}; known: {list(RESET_OPTIONS)}")
        changes: dict[str, Any] = {}
        if "world_file" in options:  # instead of the config's world, whatever it was
            changes.update({"world.file": _world_file_option(options["world_file"]), "world.preset": None,
                            "world.digest": None})
        for key in ("world_seed", "n_targets"):
            value = options.get(key)
            if key in options and (isinstance(value, bool) or not isinstance(value, int | np.integer)):
                raise ConfigError(f"reset option {key!r} must be an int, got {value!r}")
        task = episode.task
        n_targets = int(options.get("n_targets", task.n_targets))
        if task.targets is not None and "n_targets" in options and n_targets != len(task.targets):
            raise ConfigError(f"reset option n_targets={n_targets} conflicts with the fixed targets {task.targets}")
        if n_targets < 1 or int(options.get("world_seed", 0)) < 0:
            raise ConfigError(f"reset options need n_targets >= 1 and world_seed >= 0, got {options}")
        changes["world.seed"] = int(options.get("world_seed", episode.world.seed))
        changes["task.n_targets"] = n_targets
        return override(episode, changes)

    def _require_run(self) -> SearchRun:
        if self._run is None:
            raise ResetNeeded("call reset() before step() or render()")
        return self._run

    def _observation(self, run: SearchRun) -> ObsDict:
        frame = run.capture.frame
        odom = run.robot.odometry().pose
        remaining = np.zeros(len(VOCABULARY), dtype=np.int8)
        for target in run.remaining:
            remaining[_CATEGORY_INDEX[target]] = 1
        far_m = self.config.episode.robot.turtlebot.kinect.clip_far_m
        yaw = math.atan2(math.sin(odom.yaw_rad), math.cos(odom.yaw_rad))
        return {
            "rgb": np.ascontiguousarray(frame.rgb, dtype=np.uint8),
            "depth": np.clip(np.nan_to_num(frame.depth_m, nan=0.0, posinf=0.0, neginf=0.0), 0.0, far_m).astype(
                np.float32
            ),
            "odometry": np.array([odom.x_m, odom.y_m, yaw], dtype=np.float32),
            "remaining": remaining,
            **({} if run.detector is None else {"labels": label_image(run.detect(), frame.rgb.shape[:2])}),
        }

    def _info(self, run: SearchRun) -> dict[str, Any]:
        targets = run.scene.targets
        route = run.scene.route
        return {
            "progress": len(run.found) / len(targets),
            "found": tuple(run.found),
            "remaining": tuple(t for t in targets if t in run.remaining),
            "targets": targets,
            "path_length_m": run.path_length_m,
            "success": not run.remaining,
            "optimal_length_m": route.length_m if route is not None else None,
            "bumps": run.bumps,
            "sim_time_s": run.sim.time_s,
            "goal_distance_m": run.goal_distance_m,
            "world": run.episode.world.name,
            "world_seed": run.episode.world.seed,
            "episode_seed": run.episode.task.seed,
        }


def register_envs() -> None:
    """Register ``twin/FinderSearch-v0`` in Gymnasium's registry (once)."""
    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point="twin.gym.env:FinderSearchEnv")


register_envs()
