"""Episode generation on a synthetic grid: two rooms joined by a door, plus a sealed closet."""

from __future__ import annotations

import math

import numpy as np
import pytest

from finder.mapping.grid import GridSpec, OccupancyGrid
from finder.planning.costmap import CostmapConfig, build_costmap
from twin.trials.dataset import WorldRef
from twin.trials.episode_generator import EpisodeGenerator, EpisodeGeneratorConfig, SceneInstance
from twin.trials.errors import TrialsError
from twin.trials.metrics import optimal_visit_length
from twin.trials.world_episodes import CostmapGeodesic


def two_rooms() -> CostmapGeodesic:
    """10 x 5 m at 0.1 m; wall at x = 5 m with a door at y in [0.5, 1.5) m; closet sealed at x > 9 m."""
    spec = GridSpec(0.0, 0.0, 0.1, 50, 100)
    data = np.zeros(spec.shape, dtype=np.int8)
    data[[0, -1], :] = 100
    data[:, [0, -1]] = 100
    data[:, 50] = 100
    data[5:15, 50] = 0  # the door
    data[:, 90] = 100  # the closet wall, no door
    return CostmapGeodesic(build_costmap(OccupancyGrid(spec, data), CostmapConfig(inflation_radius_m=0.0)))


INSTANCES = [
    SceneInstance("tv_0", "tv", 2.05, 4.05),
    SceneInstance("tv_1", "tv", 8.05, 4.05),
    SceneInstance("bed_0", "bed", 8.05, 1.05),
    SceneInstance("sofa_0", "sofa", 2.05, 1.05),
    SceneInstance("safe_0", "safe", 9.55, 2.55),  # in the sealed closet
]


def test_geodesic_goes_through_the_door() -> None:
    geo = two_rooms()
    d = geo.distances_m((4.05, 4.05), np.array([[6.05, 4.05], [4.05, 1.05], [9.55, 2.55]]))
    assert d[1] == pytest.approx(3.0, abs=1e-9)  # straight line inside the room
    assert d[0] > 2 * math.hypot(1.0, 2.6)  # via the door's top cell (5.05, 1.45), not the 2 m straight line
    assert math.isinf(d[2])


def test_generated_episodes_are_valid_deterministic_and_store_l() -> None:
    geo = two_rooms()
    config = EpisodeGeneratorConfig(num_targets=2, success_distance_m=1.0)
    gen = EpisodeGenerator(WorldRef(seed=0), INSTANCES, geo, geo, config)
    episodes = gen.generate(np.random.default_rng(11), 6, "toy")
    fresh = EpisodeGenerator(WorldRef(seed=0), INSTANCES, geo, geo, config)
    again = fresh.generate(np.random.default_rng(11), 6, "toy")
    assert episodes == again
    for e in episodes:
        assert len(e.targets) == 2 and "safe" not in e.categories
        points = np.array([[i.x_m, i.y_m] for t in e.targets for i in t.instances])
        assert np.all(np.hypot(points[:, 0] - e.start.x_m, points[:, 1] - e.start.y_m) > 1.0)
        target = np.array([k for k, t in enumerate(e.targets) for _ in t.instances])
        start = geo.distances_m((e.start.x_m, e.start.y_m), points)
        pair = np.stack([geo.distances_m((x, y), points) for x, y in points])
        assert e.optimal_length_m == pytest.approx(optimal_visit_length(start, pair, target))
    assert any(len(t.instances) == 2 for e in episodes for t in e.targets if t.category == "tv")


def test_only_unreachable_targets_fail_clearly() -> None:
    geo = two_rooms()
    config = EpisodeGeneratorConfig(num_targets=1, max_attempts_per_episode=5, categories=("safe",))
    gen = EpisodeGenerator(WorldRef(seed=0), INSTANCES, geo, geo, config)
    with pytest.raises(TrialsError, match="no valid episode"):
        gen.sample(np.random.default_rng(0), "x")
    with pytest.raises(TrialsError, match="fewer than"):
        EpisodeGenerator(WorldRef(seed=0), INSTANCES[:1], geo, geo, EpisodeGeneratorConfig(num_targets=2))


def test_seeded_house_episodes_are_reproducible() -> None:
    from twin.trials.world_episodes import house_episode_generator

    first = house_episode_generator(3).generate(np.random.default_rng(0), 2, "w3")
    assert first == house_episode_generator(3).generate(np.random.default_rng(0), 2, "w3")
    assert all(e.world.seed == 3 and 0.0 < e.optimal_length_m < math.inf for e in first)
