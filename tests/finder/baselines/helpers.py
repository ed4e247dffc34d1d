"""Shared set-up of the baseline tests: the agent fakes of tests/agent plus a few scorers and embedders."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace

import numpy as np

from finder.agent.state import AgentConfig
from finder.mapping.grid import GridSpec, OccupancyGrid
from finder.method_config import MethodConfig
from finder.methods import AgentLike, OracleInputs, build_method
from finder.perception.embedding import TextEmbedder
from finder.perception.text_embedders import HashingEmbedder
from finder.types import Detection, OdometryReading, RgbdFrame, VelocityCommand
from tests.finder.agent.fakes import KinematicRobot, RecordingNavigator, ScriptedDetector, ZeroScorer

SPEC = GridSpec.centered(12.0, 12.0, 0.1)
NO_LOOK = AgentConfig(look_around_rad=0.0)


class RecordingScorer:
    """A SceneScorer returning ``value`` for every target; records the target lists it was asked for."""

    def __init__(self, value: float = 0.8) -> None:
        self.value = value
        self.calls: list[tuple[str, ...]] = []

    def score(self, frame: RgbdFrame, detections: Sequence[Detection], targets: Sequence[str]) -> np.ndarray:
        self.calls.append(tuple(targets))
        return np.full(len(targets), self.value, dtype=np.float32)


class DictEmbedder:
    """Hand-made unit vectors, so the test controls every cosine."""

    def __init__(self, vectors: Mapping[str, Sequence[float]]) -> None:
        self.vectors = {k: np.asarray(v, dtype=np.float32) / np.linalg.norm(v) for k, v in vectors.items()}

    def embed(self, texts: Sequence[str]) -> np.ndarray:
        return np.stack([self.vectors[t] for t in texts])


class CommandLog(KinematicRobot):
    """KinematicRobot that logs every command and can press its bumper on given ticks."""

    def __init__(self, wall_depth_m: float = 3.0, bumper_ticks: Sequence[int] = ()) -> None:
        super().__init__(wall_depth_m=wall_depth_m)
        self.commands: list[VelocityCommand] = []
        self.bumper_ticks = set(bumper_ticks)

    def command_velocity(self, command: VelocityCommand) -> None:
        self.commands.append(command)
        super().command_velocity(command)

    def odometry(self) -> OdometryReading:
        return replace(super().odometry(), bumper_pressed=self.ticks in self.bumper_ticks)


def make(
    method: str,
    script: Callable[[int], Sequence[str]] = lambda i: (),
    targets: Sequence[str] = ("tv",),
    *,
    robot: KinematicRobot | None = None,
    scorer: object | None = None,
    embedder: TextEmbedder | None = None,
    seed: int = 0,
    oracle_waypoints: Sequence[tuple[str, tuple[float, float]]] | None = None,
    oracle_grid: OccupancyGrid | None = None,
    **kwargs: object,
) -> tuple[AgentLike, KinematicRobot, RecordingNavigator]:
    robot = robot or KinematicRobot()
    nav = RecordingNavigator()
    config = MethodConfig(method, agent=kwargs.pop("agent_config", NO_LOOK), **kwargs)  # type: ignore[arg-type]
    waypoints = oracle_waypoints
    agent = build_method(
        config, robot=robot, detector=ScriptedDetector(script), scene_scorer=scorer or ZeroScorer(),  # type: ignore[arg-type]
        embedder=embedder or HashingEmbedder(), map_spec=SPEC, targets=targets,
        planner_rng=np.random.default_rng(seed), method_rng=np.random.default_rng(seed), navigator=nav,
        oracle=None if waypoints is None else OracleInputs(waypoints, oracle_grid),
    )
    return agent, robot, nav
