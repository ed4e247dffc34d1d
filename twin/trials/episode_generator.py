"""Sampling multi-object search episodes against two small Protocols: free space and geodesic distance.

Any world model plugs in by providing a ``FreeSpace`` sampler and a ``DistanceOracle``; the grid
adapter over a ``finder.planning`` costmap is in ``world_episodes.py``. An episode draws K distinct
target categories, a start pose that is not already within the success distance of any of their
instances, and stores ``l`` (``optimal_visit_length``); draws with an unreachable target are rejected.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from finder.errors import ConfigError
from twin.trials.dataset import Episode, StartPose, Target, TargetInstance, WorldRef
from twin.trials.errors import TrialsError
from twin.trials.optimal_path import optimal_visit_length

FloatArray = NDArray[np.float64]


class FreeSpace(Protocol):
    def sample_free_xy(self, rng: np.random.Generator) -> tuple[float, float]:
        """A uniformly drawn robot-centre position that is traversable."""
        ...


class DistanceOracle(Protocol):
    def distances_m(self, source_xy: tuple[float, float], points_xy: FloatArray) -> FloatArray:
        """(N,) geodesic distances from ``source_xy`` to each of the (N, 2) points; inf if unreachable."""
        ...


@dataclass(frozen=True)
class SceneInstance:
    """An object instance a target can be: category + position (metres, map frame)."""

    instance_id: str
    category: str
    x_m: float
    y_m: float


@dataclass(frozen=True)
class EpisodeGeneratorConfig:
    num_targets: int = 3
    success_distance_m: float = 1.0  # the start must be farther than this from every target instance
    max_attempts_per_episode: int = 200
    max_optimal_length_m: float = math.inf
    categories: tuple[str, ...] = ()  # allowed target categories; empty = every category in the world

    def __post_init__(self) -> None:
        if self.num_targets < 1:
            raise ConfigError(f"EpisodeGeneratorConfig.num_targets must be >= 1, got {self.num_targets}")
        if self.success_distance_m < 0:
            raise ConfigError(f"EpisodeGeneratorConfig.success_distance_m must be >= 0, got {self.success_distance_m}")
        if self.max_attempts_per_episode < 1:
            raise ConfigError("EpisodeGeneratorConfig.max_attempts_per_episode must be >= 1")


class EpisodeGenerator:
    """Episodes of one world. Instance-to-instance distances are computed once, on first use."""

    def __init__(
        self,
        world: WorldRef,
        instances: Sequence[SceneInstance],
        free_space: FreeSpace,
        oracle: DistanceOracle,
        config: EpisodeGeneratorConfig | None = None,
    ) -> None:
        self.world = world
        self.instances = tuple(instances)
        self.free_space = free_space
        self.oracle = oracle
        self.config = config or EpisodeGeneratorConfig()
        allowed = set(self.config.categories)
        self.categories = sorted({i.category for i in self.instances if not allowed or i.category in allowed})
        if len(self.categories) < self.config.num_targets:
            raise TrialsError(
                f"world {world.key} has {len(self.categories)} categories, fewer than {self.config.num_targets} targets"
            )
        self._xy = np.array([[i.x_m, i.y_m] for i in self.instances], dtype=np.float64).reshape(-1, 2)
        self._pair: FloatArray | None = None

    def pairwise_m(self) -> FloatArray:
        if self._pair is None:
            self._pair = np.stack([self.oracle.distances_m((x, y), self._xy) for x, y in self._xy])
        return self._pair

    def sample(self, rng: np.random.Generator, episode_id: str) -> Episode:
        """One episode, or ``TrialsError`` after ``max_attempts_per_episode`` rejected draws."""
        cfg = self.config
        for _ in range(cfg.max_attempts_per_episode):
            chosen = [str(c) for c in rng.choice(self.categories, size=cfg.num_targets, replace=False)]
            index = np.array([n for n, i in enumerate(self.instances) if i.category in chosen])
            target_of = np.array([chosen.index(self.instances[n].category) for n in index])
            x, y = self.free_space.sample_free_xy(rng)
            start = self.oracle.distances_m((x, y), self._xy[index])
            if np.any(np.hypot(self._xy[index, 0] - x, self._xy[index, 1] - y) <= cfg.success_distance_m):
                continue
            length = optimal_visit_length(start, self.pairwise_m()[np.ix_(index, index)], target_of,
                                          n_targets=cfg.num_targets)
            if not math.isfinite(length) or length > cfg.max_optimal_length_m:
                continue
            targets = tuple(
                Target(c, tuple(TargetInstance(self.instances[n].instance_id, self.instances[n].x_m,
                                               self.instances[n].y_m) for n in index[target_of == k]))
                for k, c in enumerate(chosen)
            )
            yaw = float(rng.uniform(-math.pi, math.pi))
            return Episode(episode_id, self.world, StartPose(x, y, yaw), targets, length)
        raise TrialsError(f"no valid episode in {cfg.max_attempts_per_episode} draws for world {self.world.key}")

    def generate(self, rng: np.random.Generator, count: int, id_prefix: str) -> list[Episode]:
        return [self.sample(rng, f"{id_prefix}-{n:04d}") for n in range(count)]
