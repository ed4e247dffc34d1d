"""The compared methods as configurations: each a named configuration of the same parts (a ``MethodSpec`` of
the table ``METHODS``), and ``MethodConfig``, a method's name and its parts' configs.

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

:mod:`finder.methods` builds a method's agent from its ``MethodConfig``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import Literal

from finder.agent.frontier_selection import FrontierSelectorConfig
from finder.agent.navigation import PlannerName, turtlebot2_navigation
from finder.agent.state import AgentConfig
from finder.agent.travel import TravelConfig
from finder.baselines.l3mvn import L3MVN_STOP_DISTANCE_M, redecision_selections
from finder.baselines.vlfm import (
    VLFM_DECISION_THRESHOLD,
    VLFM_FRONTIER_RADIUS_M,
    VLFM_KEEP_MARGIN,
    VLFM_MATCH_RADIUS_M,
    VLFM_MIN_CONFIDENCE,
    VLFM_PROMPT,
    VLFM_STOP_DISTANCE_M,
)
from finder.errors import ConfigError, FinderError
from finder.mapping.fusion import FusionConfig
from finder.mapping.maps import FinderMapsConfig
from finder.mapping.scene_map import SceneToObjectConfig
from finder.perception.tracking import TrackerConfig
from finder.planning.navigator import NavigatorConfig
from finder.planning.ompl_planner import OmplConfig

Suite = Literal["table1", "ablation"]
FrontierScoring = Literal["unified", "value", "nearest", "l3mvn", "travel"]
Motion = Literal["frontier", "random_walk", "oracle"]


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


def vlfm_profile(config: MethodConfig) -> MethodConfig:
    """``config`` with VLFM's value-map cone and update, frontier read-out and choice, prompt and stop distance."""
    maps = replace(
        config.maps,
        scene_to_object=SceneToObjectConfig("vlfm", VLFM_MIN_CONFIDENCE, VLFM_DECISION_THRESHOLD, cone="column_depth"),
        frontier=replace(
            config.maps.frontier,
            value_radius_m=VLFM_FRONTIER_RADIUS_M,
            value_reduction="positive_median",
            value_map="scene",
        ),
    )
    selector = replace(
        config.selector,
        keep_rule="last_value",
        hysteresis_margin=VLFM_KEEP_MARGIN,
        match_radius_m=VLFM_MATCH_RADIUS_M,
        min_commit_selections=0,
    )
    agent = replace(config.agent, found_distance_m=VLFM_STOP_DISTANCE_M)
    return replace(config, maps=maps, agent=agent, selector=selector, scene_prompt=VLFM_PROMPT)


def l3mvn_profile(config: MethodConfig) -> MethodConfig:
    """``config`` with L3MVN's goal period and stop distance (its random goals are
    :class:`finder.baselines.l3mvn.L3mvnSelector`'s)."""
    period = redecision_selections(config.navigator.dwa.max_linear_mps, config.agent.decision_hz)
    agent = replace(config.agent, found_distance_m=L3MVN_STOP_DISTANCE_M)
    return replace(config, agent=agent, selector=replace(config.selector, min_commit_selections=period - 1))


def eq3_literal_profile(config: MethodConfig) -> MethodConfig:
    """Finder with Eq. 3 read as printed: (C^t)^2 S in the numerator (see :mod:`finder.mapping.scene_map`)."""
    sto = replace(config.maps.scene_to_object, numerator="literal")
    return replace(config, maps=replace(config.maps, scene_to_object=sto))


def oto_local_profile(config: MethodConfig) -> MethodConfig:
    """Finder with the OtO channel read over a neighbourhood (see :mod:`finder.mapping.cooccurrence`)."""
    return replace(config, maps=replace(config.maps, oto=replace(config.maps.oto, readout="neighbourhood")))


def finder_plus_profile(config: MethodConfig) -> MethodConfig:
    """Finder+'s selector: its scores are shares of the unified map's full scale (Finder's are sums of
    up to 2K channels), so the hysteresis margin shrinks by the same factor for K = 3. Following far
    sightings (:mod:`finder.agent.sightings`) is a separate switch, off here."""
    selector = replace(config.selector, hysteresis_margin=config.selector.hysteresis_margin / 6.0)
    return replace(config, selector=selector)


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
          frontier_scoring="l3mvn", sequential=True, use_scene_to_object=False, profile=l3mvn_profile),
    MethodSpec("vlfm", "VLFM", _T1, "StO value map only, reset per target, one target at a time", sequential=True,
          frontier_scoring="value", use_object_to_object=False, reset_sto_on_switch=True, profile=vlfm_profile),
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

)
METHODS: Mapping[str, MethodSpec] = MappingProxyType({m.name: m for m in _ALL})


def method_spec(method: str) -> MethodSpec:
    """The spec of ``method``; an unknown name is a FinderError that lists the known ones."""
    if method not in METHODS:
        raise FinderError(f"unknown method {method!r}; known methods: {', '.join(METHODS)}")
    return METHODS[method]


def methods_in(suite: Suite) -> tuple[str, ...]:
    """The method names of a suite, in registry order."""
    return tuple(name for name, spec in METHODS.items() if suite in spec.suites)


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
                              "(finder.method_config.METHODS): choose the method instead, "
                              "e.g. finder_no_oto")
        if not self.map_resolution_m > 0.0:
            raise ConfigError(f"MethodConfig.map_resolution_m must be > 0, got {self.map_resolution_m}")


def resolved(config: MethodConfig) -> MethodConfig:
    """``config`` with its method's profile applied (the configs of parts the method sets itself)."""
    profile = method_spec(config.name).profile
    return config if profile is None else profile(config)
