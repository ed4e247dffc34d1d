"""The L3MVN-style baseline against L3MVN's published zero-shot rules, worked out by hand
(``ybgdgh/L3MVN``: ``main_llm_zeroshot.py``, ``agents/sem_exp.py``, ``envs/utils/fmm_planner.py``).

- candidates rank by size (+8 nearer than 3 m); equal ranks keep the components' label order,
  which scans the map row by row (never a map's semantic score: the project's OtO does not enter);
- L3MVN's loop over components starts at the second (``range(1, len(props))``), so its first
  component is never a candidate: a published bug the project does not reproduce (every
  frontier that passes the size and distance tests is a candidate);
- the first goal, and the goal of a decision without candidates, is a random point of the 24 m
  local map, each coordinate at sigmoid(6 z) of its side;
- a goal is kept 25 steps of 0.25 m: 53 decisions of the robot's 0.12 m at 0.3 m/s and 2.5 Hz;
- it stops 0.25 m from the target dilated by 0.5 m: 0.75 m (the twin keeps its turn in place at
  the start: see :mod:`finder.baselines.l3mvn`).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from finder.agent.search import FinderAgent
from finder.baselines.l3mvn import L3MVN_LOCAL_MAP_M, L3mvnScorer, L3mvnSelector, redecision_selections
from finder.mapping.frontiers import Frontier
from finder.types import Pose2D
from tests.finder.baselines.helpers import make

ORIGIN = Pose2D(0.0, 0.0, 0.0)


def _frontier(x_m: float, y_m: float, first_cell: tuple[int, int], value: float, size: int = 6) -> Frontier:
    cells = np.array([[first_cell[0], first_cell[1] + k] for k in range(size)], dtype=np.int64)
    return Frontier(x_m, y_m, cells, value, math.hypot(x_m, y_m))


def _l3mvn() -> tuple[FinderAgent, L3mvnSelector, L3mvnScorer]:
    agent, _, _ = make("l3mvn")
    assert isinstance(agent, FinderAgent)
    selector, scorer = agent.selector, agent.selector.scorer
    assert isinstance(selector, L3mvnSelector) and isinstance(scorer, L3mvnScorer)
    return agent, selector, scorer


def test_equal_ranks_keep_row_major_order_whatever_the_maps_value() -> None:
    _, _, scorer = _l3mvn()
    # Both 4 m away (no bonus), 6 cells: equal ranks. The later one in row-major order has the higher
    # map value (the OtO score this project's frontier list is sorted by): it must not come first.
    early, late = _frontier(4.0, 0.0, (10, 3), 0.0), _frontier(0.0, 4.0, (20, 1), 0.9)
    scores = scorer.score_all([late, early], ORIGIN)  # no context: shares 0.2 and 0.2, the first above 0.1
    assert scores == [pytest.approx(0.99), 2.0]


def test_the_first_component_is_a_candidate_unlike_l3mvns_loop() -> None:
    _, _, scorer = _l3mvn()
    only = _frontier(2.0, 0.0, (0, 0), 0.0)
    assert scorer.score_all([only], ORIGIN) == [2.0]


def test_the_first_goal_is_l3mvns_random_point_and_is_kept_for_the_period() -> None:
    agent, selector, _ = _l3mvn()
    assert agent.config.found_distance_m == 0.75
    assert redecision_selections(0.3, 2.5) == 53 == selector.period  # ceil(6.25 m / 0.12 m)
    z = np.random.default_rng(0).standard_normal(2)  # make() seeds the method's generator with 0
    expect = [(1.0 / (1.0 + math.exp(-6.0 * float(v))) - 0.5) * L3MVN_LOCAL_MAP_M for v in z]
    candidate = _frontier(2.0, 0.0, (0, 0), 0.0)
    first = selector.select([candidate], ORIGIN)
    assert first is not None and (first.frontier.x_m, first.frontier.y_m) == pytest.approx(tuple(expect))
    for _ in range(52):
        kept = selector.select([candidate], ORIGIN)
        assert kept is not None and kept.frontier is first.frontier
    chosen = selector.select([candidate], ORIGIN)  # the 54th decision: L3MVN's rule again
    assert chosen is not None and chosen.frontier is candidate
    other = _frontier(0.0, 2.5, (5, 0), 0.0, size=20)  # now the best candidate
    for _ in range(52):
        kept = selector.select([candidate, other], ORIGIN)
        assert kept is not None and kept.frontier is candidate  # the goal is kept the whole period
    switched = selector.select([candidate, other], ORIGIN)
    assert switched is not None and switched.frontier is other


def test_a_decision_without_candidates_draws_a_random_goal_and_a_failed_one_is_redrawn() -> None:
    _, selector, _ = _l3mvn()
    too_near = _frontier(0.3, 0.0, (0, 0), 0.0)
    first = selector.select([too_near], ORIGIN)
    assert first is not None and first.frontier.size_cells == 0
    selector.blacklist_point((first.frontier.x_m, first.frontier.y_m))  # unreachable: given up
    second = selector.select([too_near], ORIGIN)
    assert second is not None and second.frontier.size_cells == 0 and second.frontier is not first.frontier
