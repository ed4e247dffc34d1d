"""One running episode of the Gymnasium env: the simulator, the robot and the evaluator's bookkeeping.

``SearchRun`` is created by ``FinderSearchEnv.reset`` and owns its ``Simulation``. It advances the
robot by whole env steps and keeps the ground truth the env's reward needs (the true path length,
the geodesic distance to the remaining targets, which targets were found, bumps).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from finder.errors import ConfigError
from finder.perception.detector import Detector
from finder.types import Detection, Pose2D, VelocityCommand
from twin.episode.config import EpisodeConfig
from twin.episode.evaluated_robot import DeliveredFrames
from twin.episode.perception import episode_detector
from twin.episode.scene import EpisodeScene, build_scene, spawn_scene
from twin.gym.goals import GoalDistances
from twin.sim.kinect import KinectCapture
from twin.sim.robot import TurtleBot2
from twin.sim.simulation import Simulation

ObsDict = dict[str, NDArray[np.generic]]


@dataclass(frozen=True)
class StepOutcome:
    found_now: tuple[str, ...]
    distance_before_m: float  # to the targets remaining at the start of the step, from the previous pose
    distance_after_m: float  # to the same targets, from the new pose
    bumped: bool  # bumper pressed at any control tick of the step


def visible_pixels(body_ids: NDArray[np.int32], objects_by_body: Mapping[int, tuple[str, str]]) -> dict[str, int]:
    """Instance id -> segmentation pixel count (bodies of one instance summed)."""
    bodies, counts = np.unique(body_ids, return_counts=True)
    out: dict[str, int] = {}
    for body, n in zip(bodies.tolist(), counts.tolist(), strict=True):
        if body in objects_by_body:
            instance = objects_by_body[body][0]
            out[instance] = out.get(instance, 0) + int(n)
    return out


def instances_in_view(
    body_ids: NDArray[np.int32], objects_by_body: Mapping[int, tuple[str, str]], min_visible_px: int
) -> set[str]:
    """Instance ids with at least ``min_visible_px`` segmentation pixels in the frame."""
    return {i for i, n in visible_pixels(body_ids, objects_by_body).items() if n >= min_visible_px}


class SearchRun:
    """The state of one env episode (see the module docstring)."""

    def __init__(
        self,
        episode: EpisodeConfig,
        scene: EpisodeScene,
        goals: GoalDistances,
        ticks_per_step: int,
        min_visible_px: int,
        with_detector: bool = False,
    ) -> None:
        self.episode = episode
        self.scene = scene
        self.goals = goals
        self._ticks = ticks_per_step
        self._min_visible_px = min_visible_px
        self.sim = Simulation(episode.robot.sim)
        self._frames = DeliveredFrames()
        try:
            spawned = spawn_scene(self.sim, scene, episode, segmentation=True)  # found is judged by it
            self.detector: Detector | None = (
                episode_detector(episode.perception, self._frames, spawned.camera) if with_detector else None
            )
        except BaseException:
            self.sim.close()
            raise
        self.objects_by_body = spawned.spawned.objects_by_body
        self.robot: TurtleBot2 = spawned.robot
        self.remaining: list[str] = list(dict.fromkeys(scene.targets))
        self.found: list[str] = []
        self.steps = 0
        self.bumps = 0
        self.path_length_m = 0.0
        self.pose: Pose2D = self.robot.ground_truth_pose()
        self.goal_distance_m = goals.distance_m(self.pose.x_m, self.pose.y_m, self.remaining)
        self.capture: KinectCapture = self.robot.capture_with_truth()

    @classmethod
    def start(cls, episode: EpisodeConfig, ticks_per_step: int, min_visible_px: int, with_detector: bool = False,
              ) -> SearchRun:
        """Build the scene of ``episode`` (pure, may raise ConfigError) and spawn it in a new simulator."""
        scene = build_scene(episode)
        goals = GoalDistances.build(scene.world, scene.costmap, scene.targets, scene.reachable,
                                    scene.success_distance_m)
        return cls(episode, scene, goals, ticks_per_step, min_visible_px, with_detector)

    def detect(self) -> list[Detection]:
        """The episode's detector on the last capture (the env's ``labels`` observation)."""
        if self.detector is None:
            raise ConfigError("this run has no detector: FinderSearchEnvConfig.label_observation is off")
        self._frames.last_capture = self.capture
        return self.detector.detect(self.capture.frame)

    def advance(self, command: VelocityCommand) -> StepOutcome:
        """Hold ``command`` for one env step, capture a frame and judge the remaining targets."""
        self.robot.command_velocity(command)
        bumped = False
        for _ in range(self._ticks):
            self.robot.tick()
            pose = self.robot.ground_truth_pose()
            self.path_length_m += self.pose.distance_to(pose)
            self.pose = pose
            bumped |= self.robot.odometry().bumper_pressed
        self.steps += 1
        self.bumps += int(bumped)
        self.capture = self.robot.capture_with_truth()
        before = self.goal_distance_m
        after = self.goals.distance_m(self.pose.x_m, self.pose.y_m, self.remaining)
        visible = instances_in_view(self.capture.body_ids, self.objects_by_body, self._min_visible_px)
        found_now = tuple(t for t in self.remaining if self.scene.judge.is_found(t, self.pose, visible))
        for target in found_now:
            self.remaining.remove(target)
            self.found.append(target)
        self.goal_distance_m = self.goals.distance_m(self.pose.x_m, self.pose.y_m, self.remaining)
        return StepOutcome(found_now, before, after, bumped)

    def close(self) -> None:
        self.sim.close()
