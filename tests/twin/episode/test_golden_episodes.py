"""Golden episodes: tests that fail when search breaks, not only when an episode crashes.

A fixed small house per method family, each with a pinned expectation: Finder finds its target
within a step bound; the Oracle succeeds on a path within a tolerance of the optimal route ``l``;
every registered method gives the same row twice from the same seeds (docs/design.md rule 5).
"""

from __future__ import annotations

import dataclasses

import pytest

from finder.method_config import METHODS
from finder.types import StopReason
from tests.small_house import small_episode
from twin.config_files import override
from twin.episode.run import run_episode

pytestmark = pytest.mark.slow

BASE = small_episode({"task.seed": 0, "task.n_targets": 1, "task.max_decision_steps": 200})


def test_finder_finds_the_toilet_of_small_house_0() -> None:
    # The toilet is found in well under 100 decision steps (the bound leaves room for small changes
    # of path that are not regressions).
    row = run_episode(override(BASE, {"world.seed": 0}))
    assert row.targets == ("toilet",)
    assert row.success and row.found == ("toilet",) and row.false_claims == ()
    assert row.stop_reason is StopReason.ALL_FOUND and row.decision_steps <= 100


def test_the_oracle_drives_the_optimal_route() -> None:
    # Its approach points lie 0.4 m inside the 1 m success region that l is measured to, and the
    # navigator stops within 0.25 m of them: the path may be shorter than l by that much, and the
    # dynamic-window controller's arcs make it longer (measured: 4.60 m against l = 4.60 m).
    row = run_episode(override(BASE, {"world.seed": 2, "method.name": "oracle"}))
    assert row.success and row.stop_reason is StopReason.ALL_FOUND
    assert row.optimal_length_m - 0.3 <= row.path_length_m <= 1.15 * row.optimal_length_m + 0.3
    assert row.mspl >= 0.85


@pytest.mark.parametrize("method", sorted(METHODS))
def test_every_method_gives_the_same_row_from_the_same_seeds(method: str) -> None:
    config = override(BASE, {"world.seed": 1, "method.name": method, "task.max_decision_steps": 12})
    first, second = run_episode(config), run_episode(config)
    assert first.decision_steps >= 1 and not first.failed
    assert dataclasses.replace(second, wall_time_s=first.wall_time_s) == first
