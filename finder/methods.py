"""The method registry: every compared method is a named configuration of the same parts.

Table I (paper V-A) and Table II (ablations) are suites of these names. One line per method:

- ``random_walk``: a random discrete action (forward 0.25 m / turn 30 deg left or right) per
  decision, executed at velocity level; perceives and declares found with the common rule but
  never plans towards a target (lower bound).
- ``nearest_frontier``: Finder's agent with the nearest frontier and no semantic scores; all
  targets at once; goes to the targets it detects.
- ``cow``: CoW-style: nearest-frontier exploration, detection only, one target at a time (the
  others are not searched for until the current one is found), prompt reset after each find.
- ``vlfm``: VLFM-style: StO only (OtO disabled in fusion), one target at a time, the StO value
  and confidence maps reset when the target changes, with VLFM's value-map update, frontier
  read-out, prompt and stop distance (:mod:`finder.baselines.vlfm` says what follows its code).
- ``l3mvn``: L3MVN zero-shot: one target at a time; L3MVN's choice among at most four frontier
  candidates by how well the current target fits the room their nearby categories describe
  (:mod:`finder.baselines.l3mvn` says what follows its code); no StO.
- ``finder_no_sto``: Finder with StO disabled in fusion (unified = OtO); all targets at once.
- ``finder_no_oto``: Finder with OtO disabled in fusion (unified = StO); all targets at once.
- ``finder``: the full method: all targets at once, unified map of Eq. 6, Eq. 3 read as its ref.
  [23] (VLFM) computes it.
- ``finder_eq3_literal``: Finder with Eq. 3 read as printed ((C^t)^2 S in the numerator).
- ``finder_plus``: Finder+ (beyond the paper): Finder's maps, each frontier's value traded against
  the geodesic travel to it (:mod:`finder.agent.travel`).
- ``oracle``: given ground-truth approach points in the optimal order, drives to them with the
  navigator and declares each found on arrival (upper bound).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import Literal, Protocol

import numpy as np

from finder.agent.frontier_selection import (
    FrontierScorer,
    FrontierSelector,
    FrontierSelectorConfig,
    NearestFrontierScorer,
    UnifiedValueScorer,
)
from finder.agent.navigation import GoalNavigator, PlannedNavigator, PlannerName, make_planner, turtlebot2_navigation
from finder.agent.search import FinderAgent
from finder.agent.state import AgentConfig, AgentStatus, FoundTarget, MotionPolicy, TargetSwitchHook
from finder.agent.travel import TravelAwareScorer, TravelConfig, finder_plus_profile
from finder.baselines.l3mvn import L3mvnScorer
from finder.baselines.oracle import OracleAgent
from finder.baselines.random_walk import RandomWalkPolicy
from finder.baselines.scorers import NullSceneScorer, SceneMapReset
from finder.baselines.vlfm import eq3_literal_profile, oto_local_profile, vlfm_profile
from finder.errors import ConfigError, FinderError
from finder.mapping.frontiers import Frontier
from finder.mapping.fusion import FusionConfig
from finder.mapping.grid import GridSpec, OccupancyGrid
from finder.mapping.maps import FinderMaps, FinderMapsConfig
from finder.perception.detector import Detector
from finder.perception.embedding import TextEmbedder
from finder.perception.scene_scorer import SceneScorer
from finder.perception.tracking import TargetTracker, TrackerConfig
from finder.planning.navigator import NavigatorConfig
from finder.planning.ompl_planner import OmplConfig
from finder.robot import Robot

Suite = Literal["table1", "ablation"]
FrontierScoring = Literal["unified", "nearest", "l3mvn", "travel"]
Motion = Literal["frontier", "random_walk", "oracle"]
XY = tuple[float, float]


@dataclass(frozen=True)
class MethodSpec:
    """One method: a name, its table label, its suites and the switches the factory reads."""

    name: str
    label: str
    suites: frozenset[Suite]
    summary: str
    motion: Motion = "frontier"
    frontier_scoring: FrontierScoring = "unified"
    sequential: bool = False  # one target at a time, prompt reset after each find
    use_scene_to_object: bool = True
    use_object_to_object: bool = True
    reset_sto_on_switch: bool = False
    needs_oracle_waypoints: bool = False
    profile: Callable[[MethodConfig], MethodConfig] | None = None  # the method's own part configs


_T1: frozenset[Suite] = frozenset({"table1"})
_AB: frozenset[Suite] = frozenset({"ablation"})

_ALL = (
    MethodSpec("random_walk", "Random Walk", _T1, "random discrete actions; lower bound", motion="random_walk",
          frontier_scoring="nearest", use_scene_to_object=False),
    MethodSpec("nearest_frontier", "Nearest Frontier", frozenset(), "nearest frontier, all targets, no semantics",
          frontier_scoring="nearest", use_scene_to_object=False),
    MethodSpec("cow", "CoW", _T1, "nearest frontier, detection only, one target at a time", frontier_scoring="nearest",
          sequential=True, use_scene_to_object=False),
    MethodSpec("l3mvn", "L3MVN (Zero-Shot)", _T1, "frontier = text cosine of nearby map labels, one target at a time",
          frontier_scoring="l3mvn", sequential=True, use_scene_to_object=False),
    MethodSpec("vlfm", "VLFM", _T1, "StO value map only, reset per target, one target at a time", sequential=True,
          use_object_to_object=False, reset_sto_on_switch=True, profile=vlfm_profile),
    MethodSpec("finder_no_sto", "Finder w/o StO", _AB, "unified map without StO", use_scene_to_object=False),
    MethodSpec("finder_no_oto", "Finder w/o OtO", _AB, "unified map without OtO", use_object_to_object=False),
    MethodSpec("finder_eq3_literal", "Finder (Eq. 3 as printed)", _AB, "Finder with (C^t)^2 S in Eq. 3's numerator",
          profile=eq3_literal_profile),
    MethodSpec("finder", "Finder", _T1 | _AB, "StO + OtO unified map, all targets at once"),
    MethodSpec("finder_oto_local", "Finder, OtO over 1.5 m", frozenset(),
          "Finder with OtO as the best co-occurring object within 1.5 m", profile=oto_local_profile),
    MethodSpec("finder_plus", "Finder+ (travel-aware)", frozenset(), "Finder's maps, frontier value minus travel cost",
          frontier_scoring="travel", profile=finder_plus_profile),
    MethodSpec("oracle", "Oracle", _T1, "ground-truth optimal route; upper bound", motion="oracle",
          needs_oracle_waypoints=True),

)  # fmt: skip
METHODS: Mapping[str, MethodSpec] = MappingProxyType({m.name: m for m in _ALL})


def method_spec(method: str) -> MethodSpec:
    """The spec of ``method``; an unknown name is a FinderError that lists the known ones."""
    if method not in METHODS:
        raise FinderError(f"unknown method {method!r}; known methods: {', '.join(METHODS)}")
    return METHODS[method]


def methods_in(suite: Suite) -> tuple[str, ...]:
    """The method names of a suite, in registry order."""
    return tuple(name for name, spec in METHODS.items() if suite in spec.suites)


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
class MethodConfig:
    """A method and the configuration of every part it is built from."""

    name: str = "finder"  # a name of METHODS
    agent: AgentConfig = field(default_factory=AgentConfig)
    maps: FinderMapsConfig = field(default_factory=FinderMapsConfig)
    map_resolution_m: float = 0.05  # VLFM's cell size
    navigator: NavigatorConfig = field(default_factory=turtlebot2_navigation)
    planner: PlannerName = "astar"
    ompl: OmplConfig = field(default_factory=OmplConfig)  # with planner "ompl"
    selector: FrontierSelectorConfig = field(default_factory=FrontierSelectorConfig)
    travel: TravelConfig = field(default_factory=TravelConfig)  # Finder+'s travel cost (finder_plus only)
    tracker: TrackerConfig = field(default_factory=TrackerConfig)
    scene_prompt: str | None = None  # the scene scorer's target prompt; None: the scorer's own

    def __post_init__(self) -> None:
        method_spec(self.name)  # an unknown method fails here, naming the known ones
        if self.agent.sequential or self.maps.fusion != FusionConfig():
            raise ConfigError("method.agent.sequential and method.maps.fusion are the method's own switches "
                              "(finder.methods.METHODS): choose the method instead, e.g. finder_no_oto")  # fmt: skip
        if not self.map_resolution_m > 0.0:
            raise ConfigError(f"MethodConfig.map_resolution_m must be > 0, got {self.map_resolution_m}")


@dataclass(frozen=True)
class OracleInputs:
    """What only the Oracle is given, by the evaluator: approach points in the optimal order, and the
    ground-truth map to plan on (None: it maps its own depth frames)."""

    waypoints: Sequence[tuple[str, XY]]
    grid: OccupancyGrid | None = None


def resolved(config: MethodConfig) -> MethodConfig:
    """``config`` with its method's profile applied (the configs of parts the method sets itself)."""
    profile = method_spec(config.name).profile
    return config if profile is None else profile(config)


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
    selector = FrontierSelector(_frontier_scorer(m.frontier_scoring, maps, embedder, config), config.selector)
    return FinderAgent(
        robot, detector, scene_scorer if m.use_scene_to_object else NullSceneScorer(), maps, planned(maps), selector,
        targets, agent_cfg, tracker=TargetTracker(config.tracker), motion=motion, on_target_switch=hook,
    )  # fmt: skip


def _frontier_scorer(kind: FrontierScoring, maps: FinderMaps, embedder: TextEmbedder,
                     config: MethodConfig) -> FrontierScorer:  # fmt: skip
    if kind == "nearest":
        return NearestFrontierScorer()
    if kind == "l3mvn":
        return L3mvnScorer(maps, embedder)
    if kind == "travel":
        return TravelAwareScorer(maps, config.navigator.costmap, config.travel)
    return UnifiedValueScorer()

