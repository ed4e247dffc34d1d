"""The method registry: names, suites, immutability, errors, and which parts each method gets."""

from __future__ import annotations

import pytest

from finder.agent.frontier_selection import NearestFrontierScorer, UnifiedValueScorer
from finder.agent.search import FinderAgent
from finder.agent.travel import TravelAwareScorer
from finder.baselines.l3mvn import L3mvnScorer
from finder.baselines.oracle import OracleAgent
from finder.baselines.random_walk import RandomWalkPolicy
from finder.baselines.scorers import NullSceneScorer, SceneMapReset
from finder.errors import FinderError
from finder.method_config import METHODS, method_spec, methods_in
from finder.perception.text_embedders import HashingEmbedder
from tests.finder.baselines.helpers import make

NAMES = (
    "random_walk", "nearest_frontier", "cow", "vlfm", "l3mvn", "finder_no_sto", "finder_no_oto", "finder_eq3_literal",
    "finder", "finder_oto_local", "finder_plus", "oracle",
)


def test_registry_lists_exactly_the_methods() -> None:
    assert set(METHODS) == set(NAMES)
    assert all(spec.name == name and spec.label for name, spec in METHODS.items())
    assert methods_in("ablation") == ("finder_no_sto", "finder_no_oto", "finder_eq3_literal", "finder")
    assert set(methods_in("table1")) == {"random_walk", "cow", "l3mvn", "vlfm", "finder", "oracle"}


def test_oto_local_reads_the_channel_over_a_neighbourhood_and_finder_does_not() -> None:
    from finder.method_config import MethodConfig, resolved

    assert resolved(MethodConfig("finder_oto_local")).maps.oto.readout == "neighbourhood"
    assert resolved(MethodConfig("finder")).maps.oto.readout == "cell"


def test_registry_is_immutable() -> None:
    with pytest.raises(TypeError):
        METHODS["mine"] = METHODS["finder"]  # type: ignore[index]


def test_unknown_method_lists_the_known_ones() -> None:
    with pytest.raises(FinderError, match=r"known methods: .*finder_no_oto.*oracle"):
        method_spec("multion")
    with pytest.raises(FinderError, match="unknown method 'clip'"):
        make("clip")


def test_oracle_needs_waypoints() -> None:
    with pytest.raises(FinderError, match="the oracle needs its waypoints"):
        make("oracle")


@pytest.mark.parametrize("name", NAMES[:-1])
def test_parts_follow_the_spec(name: str) -> None:
    spec = METHODS[name]
    agent, _, _ = make(name)
    assert isinstance(agent, FinderAgent)
    fusion = agent.maps.config.fusion
    assert (fusion.use_scene_to_object, fusion.use_object_to_object) == (
        spec.use_scene_to_object, spec.use_object_to_object)
    assert agent.config.sequential is spec.sequential
    assert isinstance(agent.scene_scorer, NullSceneScorer) is (not spec.use_scene_to_object)
    assert isinstance(agent.motion, RandomWalkPolicy) is (name == "random_walk")
    assert isinstance(agent.on_target_switch, SceneMapReset) is (name == "vlfm")
    scorer = {"nearest": NearestFrontierScorer, "unified": UnifiedValueScorer, "value": UnifiedValueScorer,
              "l3mvn": L3mvnScorer, "travel": TravelAwareScorer}[spec.frontier_scoring]
    assert isinstance(agent.selector.scorer, scorer)


def test_oracle_is_its_own_agent() -> None:
    agent, _, _ = make("oracle", oracle_waypoints=[("tv", (1.0, 0.0))])
    assert isinstance(agent, OracleAgent) and agent.remaining == ["tv"] and agent.frontiers == []


def test_method_profiles_set_the_parts_their_published_code_fixes() -> None:
    from finder.baselines.vlfm import VLFM_PROMPT
    from finder.method_config import MethodConfig, resolved

    vlfm = resolved(MethodConfig("vlfm"))
    sto = vlfm.maps.scene_to_object
    assert (sto.numerator, sto.min_confidence, sto.decision_threshold) == ("vlfm", 0.25, 0.35)
    assert (vlfm.maps.frontier.value_radius_m, vlfm.maps.frontier.value_reduction) == (0.5, "positive_median")
    assert vlfm.maps.frontier.value_map == "scene" and sto.cone == "column_depth"
    sel = vlfm.selector
    kept = (sel.keep_rule, sel.hysteresis_margin, sel.match_radius_m, sel.min_commit_selections)
    assert kept == ("last_value", 0.01, 0.5, 0)
    assert vlfm.agent.found_distance_m == 0.9 and vlfm.scene_prompt == VLFM_PROMPT
    assert resolved(vlfm) == vlfm  # a profile sets values: applying it twice changes nothing
    l3mvn = resolved(MethodConfig("l3mvn"))
    assert l3mvn.agent.found_distance_m == 0.75
    assert l3mvn.selector.min_commit_selections == 52 and resolved(l3mvn) == l3mvn  # 53 decisions a goal
    finder = resolved(MethodConfig("finder"))
    assert finder.maps.scene_to_object.numerator == "vlfm"  # ref. [23]
    literal = resolved(MethodConfig("finder_eq3_literal"))
    assert literal.maps.scene_to_object.numerator == "literal"
    assert literal.maps.frontier == finder.maps.frontier and literal.agent == finder.agent


def test_profiles_reach_the_parts_build_method_builds() -> None:
    from finder.baselines.vlfm import VLFM_PROMPT
    from twin.episode.perception import episode_scene_scorer

    agent, _, _ = make("vlfm")
    assert isinstance(agent, FinderAgent)
    sto = agent.maps.scene.config
    assert (sto.numerator, sto.min_confidence, sto.decision_threshold) == ("vlfm", 0.25, 0.35)
    assert agent.maps.config.frontier.value_reduction == "positive_median" and agent.config.found_distance_m == 0.9
    plain, _, _ = make("finder")
    assert isinstance(plain, FinderAgent) and plain.maps.config.frontier.value_reduction == "max"
    scorer = episode_scene_scorer("caption", HashingEmbedder(), VLFM_PROMPT)
    assert scorer.config.target_prompt == VLFM_PROMPT  # type: ignore[attr-defined]
