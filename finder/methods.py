"""Building a method's agent from its :class:`finder.method_config.MethodConfig` (the module that lists the
methods): every part is built here from the config, the same way in the twin and on a robot."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Protocol

import numpy as np

from finder.agent.frontier_selection import (
    FrontierScorer,
    FrontierSelector,
    NearestFrontierScorer,
    UnifiedValueScorer,
)
from finder.agent.navigation import GoalNavigator, PlannedNavigator, make_planner
from finder.agent.search import FinderAgent
from finder.agent.state import AgentStatus, FoundTarget, MotionPolicy, TargetSwitchHook
from finder.agent.travel import TravelAwareScorer
from finder.baselines.l3mvn import L3mvnScorer, L3mvnSelector
from finder.baselines.oracle import OracleAgent
from finder.baselines.random_walk import RandomWalkPolicy
from finder.baselines.scorers import NullSceneScorer, SceneMapReset
from finder.errors import FinderError
from finder.mapping.frontiers import Frontier
from finder.mapping.fusion import FusionConfig
from finder.mapping.grid import GridSpec, OccupancyGrid
from finder.mapping.maps import FinderMaps
from finder.method_config import FrontierScoring, MethodConfig, method_spec, resolved
from finder.perception.detector import Detector
from finder.perception.embedding import TextEmbedder
from finder.perception.scene_scorer import SceneScorer
from finder.perception.tracking import TargetTracker
from finder.robot import Robot

XY = tuple[float, float]


class AgentLike(Protocol):
    """What an episode loop needs of any method's agent."""

    @property
    def found(self) -> Sequence[FoundTarget]: ...

    @property
    def remaining(self) -> Sequence[str]: ...

    @property
    def maps(self) -> FinderMaps | None: ...

    @property
    def frontiers(self) -> Sequence[Frontier]: ...

    @property
    def navigator(self) -> GoalNavigator: ...

    def step(self) -> AgentStatus: ...


@dataclass(frozen=True)
class OracleInputs:
    """What only the Oracle is given, by the evaluator: approach points in the optimal order, and the
    ground-truth map to plan on (None: it maps its own depth frames)."""

    waypoints: Sequence[tuple[str, XY]]
    grid: OccupancyGrid | None = None


def build_method(
    config: MethodConfig,
    *,
    robot: Robot,
    detector: Detector,
    scene_scorer: SceneScorer,
    embedder: TextEmbedder,
    map_spec: GridSpec,
    targets: Sequence[str],
    planner_rng: np.random.Generator,
    method_rng: np.random.Generator,
    oracle: OracleInputs | None = None,
    navigator: GoalNavigator | None = None,
) -> AgentLike:
    """The agent of ``config.name`` (see the module docstring), every part built here from ``config``.

    ``planner_rng`` seeds the sampling planner, ``method_rng`` the random walk. The navigator clears
    obstacles in the maps the agent builds (a recovery), so the maps come first. A given
    ``navigator`` (a test's fake) replaces the planned one of ``config``.
    """
    m = method_spec(config.name)
    config = resolved(config)
    agent_cfg = replace(config.agent, sequential=m.sequential)
    maps_cfg = replace(config.maps, fusion=FusionConfig(m.use_scene_to_object, m.use_object_to_object))
    planner = make_planner(config.planner, planner_rng, config.ompl)

    def planned(maps: FinderMaps | None) -> GoalNavigator:
        clear = None if maps is None else maps.occupancy.clear_disc
        return navigator or PlannedNavigator.build(planner, config.navigator, clear)

    if m.motion == "oracle":
        if oracle is None:
            raise FinderError("the oracle needs its waypoints (computed by the twin from ground truth)")
        own_maps = None if oracle.grid is not None else FinderMaps(map_spec, embedder, (), maps_cfg)
        return OracleAgent(robot, planned(own_maps), oracle.waypoints, agent_cfg, grid=oracle.grid, maps=own_maps)
    maps = FinderMaps(map_spec, embedder, (), maps_cfg)
    motion: MotionPolicy | None = None
    if m.motion == "random_walk":
        agent_cfg = replace(agent_cfg, look_around_rad=0.0)
        motion = RandomWalkPolicy(method_rng)
    hook: TargetSwitchHook | None = SceneMapReset(maps) if m.reset_sto_on_switch else None
    scorer = _frontier_scorer(m.frontier_scoring, maps, embedder, config)
    selector = (
        # its random goals, kept as long as its choices (the profile's commitment)
        L3mvnSelector(scorer, config.selector, method_rng, config.selector.min_commit_selections + 1, maps.spec)
        if m.frontier_scoring == "l3mvn"
        else FrontierSelector(scorer, config.selector)
    )
    return FinderAgent(
        robot, detector, scene_scorer if m.use_scene_to_object else NullSceneScorer(), maps, planned(maps), selector,
        targets, agent_cfg, tracker=TargetTracker(config.tracker), motion=motion, on_target_switch=hook,
    )


def _frontier_scorer(kind: FrontierScoring, maps: FinderMaps, embedder: TextEmbedder,
                     config: MethodConfig) -> FrontierScorer:
    if kind == "nearest":
        return NearestFrontierScorer()
    if kind == "value":  # the frontier's value alone (VLFM ranks by it, with no distance term)
        return UnifiedValueScorer(distance_weight_per_m=0.0)
    if kind == "l3mvn":
        return L3mvnScorer(maps, embedder)
    if kind == "travel":
        return TravelAwareScorer(maps, config.navigator.costmap, config.travel)
    return UnifiedValueScorer()

