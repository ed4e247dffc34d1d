"""Frontier selection: scorers, hysteresis, blacklist (hand-built frontier lists)."""

from __future__ import annotations

import pytest

from finder.agent_frontiers import (
    FrontierSelector,
    FrontierSelectorConfig,
    NearestFrontierScorer,
    UnifiedValueScorer,
)
from finder.errors import ConfigError
from finder.types import Pose2D
from tests.agent.fakes import frontier

ROBOT = Pose2D(0.0, 0.0, 0.0)


def test_unified_scorer_picks_the_highest_value() -> None:
    sel = FrontierSelector(UnifiedValueScorer())
    choice = sel.select([frontier(1.0, 0.0, 0.2), frontier(5.0, 0.0, 0.6), frontier(-2.0, 0.0, 0.4)], ROBOT)
    assert choice is not None and (choice.frontier.x_m, choice.kept) == (5.0, False)


def test_unified_scorer_breaks_value_ties_by_distance() -> None:
    sel = FrontierSelector(UnifiedValueScorer())
    choice = sel.select([frontier(4.0, 0.0, 0.5), frontier(0.0, 2.0, 0.5)], ROBOT)
    assert choice is not None and choice.frontier.y_m == 2.0


def test_nearest_scorer_is_the_baseline() -> None:
    sel = FrontierSelector(NearestFrontierScorer())
    choice = sel.select([frontier(1.0, 1.0, 0.0), frontier(5.0, 0.0, 0.9), frontier(-0.5, 0.5, 0.1)], ROBOT)
    assert choice is not None and choice.frontier.x_m == -0.5


def test_hysteresis_keeps_the_current_frontier_against_a_small_improvement() -> None:
    sel = FrontierSelector(UnifiedValueScorer(0.0), FrontierSelectorConfig(hysteresis_margin=0.1))
    sel.select([frontier(3.0, 0.0, 0.5), frontier(-3.0, 0.0, 0.4)], ROBOT)
    # The midpoint moved a little and a rival improved by less than the margin: keep.
    kept = sel.select([frontier(3.2, 0.1, 0.5), frontier(-3.0, 0.0, 0.58)], ROBOT)
    assert kept is not None and kept.kept and kept.frontier.x_m == 3.2
    # A rival beating it by more than the margin wins.
    switched = sel.select([frontier(3.2, 0.1, 0.5), frontier(-3.0, 0.0, 0.65)], ROBOT)
    assert switched is not None and not switched.kept and switched.frontier.x_m == -3.0


def test_a_vanished_current_frontier_is_replaced() -> None:
    sel = FrontierSelector(UnifiedValueScorer(0.0), FrontierSelectorConfig(hysteresis_margin=1.0))
    sel.select([frontier(3.0, 0.0, 0.5)], ROBOT)
    choice = sel.select([frontier(-3.0, 0.0, 0.1)], ROBOT)
    assert choice is not None and choice.frontier.x_m == -3.0


def test_blacklisted_frontiers_are_skipped_and_none_when_all_are() -> None:
    sel = FrontierSelector(UnifiedValueScorer(), FrontierSelectorConfig(blacklist_radius_m=0.5))
    fs = [frontier(3.0, 0.0, 0.9), frontier(-3.0, 0.0, 0.1)]
    sel.blacklist_point((3.1, 0.2))
    choice = sel.select(fs, ROBOT)
    assert choice is not None and choice.frontier.x_m == -3.0
    sel.blacklist_point((-3.0, 0.0))
    assert sel.select(fs, ROBOT) is None
    assert sel.current is None


def test_blacklisting_the_current_frontier_clears_it() -> None:
    sel = FrontierSelector(UnifiedValueScorer())
    sel.select([frontier(3.0, 0.0, 0.9)], ROBOT)
    sel.blacklist_point((3.0, 0.0))
    assert sel.current is None


def test_config_validation() -> None:
    with pytest.raises(ConfigError):
        FrontierSelectorConfig(hysteresis_margin=-1.0)
