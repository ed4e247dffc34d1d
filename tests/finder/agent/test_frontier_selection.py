"""Frontier selection: scorers, hysteresis, blacklist (hand-built frontier lists)."""

from __future__ import annotations

import pytest

from finder.agent.frontier_selection import (
    FrontierSelector,
    FrontierSelectorConfig,
    NearestFrontierScorer,
    UnifiedValueScorer,
)
from finder.errors import ConfigError
from finder.types import Pose2D
from tests.finder.agent.fakes import frontier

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
    cfg = FrontierSelectorConfig(hysteresis_margin=0.1, min_commit_selections=0)  # the margin alone
    sel = FrontierSelector(UnifiedValueScorer(0.0), cfg)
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


def test_a_new_frontier_is_kept_for_the_commitment_period_even_against_a_clear_winner() -> None:
    cfg = FrontierSelectorConfig(hysteresis_margin=0.0, min_commit_selections=2)
    sel = FrontierSelector(UnifiedValueScorer(0.0), cfg)
    sel.select([frontier(3.0, 0.0, 0.5)], ROBOT)
    rival = [frontier(3.1, 0.0, 0.5), frontier(-3.0, 0.0, 0.9)]
    assert [c.kept for c in (sel.select(rival, ROBOT), sel.select(rival, ROBOT))] == [True, True]  # type: ignore[union-attr]
    switched = sel.select(rival, ROBOT)
    assert switched is not None and switched.frontier.x_m == -3.0 and not switched.kept


def test_a_ban_expires_and_doubles_with_each_strike_until_permanent() -> None:
    cfg = FrontierSelectorConfig(blacklist_selections=2, max_strikes=3, min_commit_selections=0)
    sel = FrontierSelector(UnifiedValueScorer(0.0), cfg)
    fs = [frontier(3.0, 0.0, 0.9), frontier(-3.0, 0.0, 0.1)]
    sel.blacklist_point((3.0, 0.0))
    picks = [sel.select(fs, ROBOT).frontier.x_m for _ in range(3)]  # type: ignore[union-attr]
    assert picks == [-3.0, 3.0, 3.0]  # banned for 2 selections, then retried
    sel.blacklist_point((3.0, 0.0))  # second strike: 4 selections
    picks = [sel.select(fs, ROBOT).frontier.x_m for _ in range(5)]  # type: ignore[union-attr]
    assert picks == [-3.0, -3.0, -3.0, 3.0, 3.0]
    sel.blacklist_point((3.0, 0.0))  # third strike: permanent, and release() does not lift it
    assert not sel.release()
    assert all(sel.select(fs, ROBOT).frontier.x_m == -3.0 for _ in range(20))  # type: ignore[union-attr]


def test_release_lifts_temporary_bans_when_nothing_else_is_left() -> None:
    sel = FrontierSelector(UnifiedValueScorer(0.0))
    fs = [frontier(3.0, 0.0, 0.9)]
    sel.blacklist_point((3.0, 0.0))
    assert sel.select(fs, ROBOT) is None
    assert sel.release()
    choice = sel.select(fs, ROBOT)
    assert choice is not None and choice.frontier.x_m == 3.0
