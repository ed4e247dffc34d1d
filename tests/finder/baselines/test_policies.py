"""L3MVN's zero-shot frontier choice, the random walk, the ablations' unified maps and the oracle agent."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from finder.agent.search import FinderAgent
from finder.agent.state import AgentPhase
from finder.baselines.l3mvn import L3mvnScorer
from finder.baselines.oracle import OracleAgent
from finder.baselines.random_walk import ACTIONS, RandomWalkConfig
from finder.mapping.grid import OccupancyGrid
from finder.types import Pose2D, StopReason, VelocityCommand
from tests.finder.agent.fakes import frontier
from tests.finder.baselines.helpers import SPEC, CommandLog, DictEmbedder, make

ORIGIN = Pose2D(0.0, 0.0, 0.0)


def _paint(agent: FinderAgent, label: str, x_m: float, y_m: float, value: float = 0.9) -> None:
    agent.maps.semantic.add_labels([label])
    r, c = (int(v) for v in SPEC.world_to_cell(x_m, y_m))
    agent.maps.semantic.channel(label)[r - 1 : r + 2, c - 1 : c + 2] = value


def _l3mvn_embedder() -> DictEmbedder:
    """The six goal categories as unit vectors; the sofa's room points at the TV, the toilet's away from it."""
    names = ("chair", "bed", "plant", "toilet", "tv", "sofa")
    vectors: dict[str, list[float]] = {n: [float(i == k) for i in range(6)] for k, n in enumerate(names)}
    vectors["A room containing sofa."] = vectors["tv"]  # cosine 1 with tv, 0 with the rest
    vectors["A room containing toilet."] = vectors["toilet"]
    return DictEmbedder(vectors)


def test_l3mvn_takes_a_candidate_whose_room_fits_the_target_whatever_its_rank() -> None:
    agent, _, _ = make("l3mvn", targets=("tv", "bed"), embedder=_l3mvn_embedder())
    assert isinstance(agent, FinderAgent) and agent.maps.targets == ("tv",)
    _paint(agent, "sofa", 3.0, 0.0)
    _paint(agent, "toilet", -3.0, 0.0)
    scorer = agent.selector.scorer
    assert isinstance(scorer, L3mvnScorer)
    # Ranks: near_toilet 2.06 m away (6 cells + 8 for < 3 m = 14), then near_sofa and bare (6 each).
    near_sofa, near_toilet, bare = frontier(4.5, 0.0, 0.0), frontier(-2.0, 0.5, 0.0), frontier(0.0, 4.0, 0.0)
    assert scorer.context(4.5, 0.0) == ["sofa"] and scorer.context(0.0, 4.0) == []
    # Softmax of cosines / 0.1: tv 10 against five zeros -> e^10 / (e^10 + 5) = 0.99966 > 0.3.
    assert scorer.shares(["sofa"])[4] == pytest.approx(math.exp(10) / (math.exp(10) + 5), rel=1e-5)
    assert scorer.target_share(bare, 6 / 14) == pytest.approx(6 / 14 * 0.1 + 0.1)  # no context: size
    opening = agent.selector.select([near_toilet, bare, near_sofa], ORIGIN)  # L3MVN's first goal is random
    assert opening is not None and opening.frontier.size_cells == 0
    agent.selector.blacklist_point((opening.frontier.x_m, opening.frontier.y_m))  # it failed: decide anew
    choice = agent.selector.select([near_toilet, bare, near_sofa], ORIGIN)
    assert choice is not None and choice.frontier is near_sofa


def test_l3mvn_falls_back_to_rank_order_above_0_1_and_to_the_nearest_without_candidates() -> None:
    agent, _, _ = make("l3mvn", targets=("tv",), embedder=_l3mvn_embedder())
    assert isinstance(agent, FinderAgent)
    _paint(agent, "toilet", -3.0, 0.0)
    scorer = agent.selector.scorer
    assert isinstance(scorer, L3mvnScorer)
    near_toilet, far_a, far_b = frontier(-2.0, 0.5, 0.0), frontier(4.5, 0.0, 0.0), frontier(0.0, 4.0, 0.0)
    # Shares in rank order: toilet room ~0 (< 0.1), then 0.143 and 0.143: the first above 0.1 is far_a.
    assert scorer.choose([4.5e-5, 0.143, 0.143]) == 1 and scorer.choose([0.05, 0.02]) == 0
    assert scorer.choose([0.12, 0.35, 0.2]) == 1
    scores = scorer.score_all([near_toilet, far_a, far_b], ORIGIN)
    assert scores[1] == 2.0 and scores[0] == pytest.approx(1.0) and scores[2] == pytest.approx(0.98)
    too_near, too_far = frontier(0.3, 0.0, 0.0), frontier(6.0, 0.0, 0.0)
    assert scorer.score_all([too_far, too_near], ORIGIN) == pytest.approx([-1.006, -1.0003])


def _walk(seed: int, steps: int = 25) -> tuple[list[Pose2D], FinderAgent, CommandLog]:
    robot = CommandLog(wall_depth_m=3.0)
    agent, _, nav = make("random_walk", robot=robot, seed=seed)
    assert isinstance(agent, FinderAgent)
    poses = []
    for _ in range(steps):
        status = agent.step()
        assert status.phase is AgentPhase.POLICY and status.goal is None
        poses.append(robot.pose)
    assert nav.goals == []  # it never plans
    return poses, agent, robot


def test_random_walk_is_reproducible_and_uses_the_discrete_actions() -> None:
    poses_a, agent_a, robot = _walk(7)
    poses_b, agent_b, _ = _walk(7)
    _, agent_c, _ = _walk(8)
    assert poses_a == poses_b and agent_a.motion.actions == agent_b.motion.actions  # type: ignore[union-attr]
    assert agent_a.motion.actions != agent_c.motion.actions  # type: ignore[union-attr]
    assert set(agent_a.motion.actions) <= set(ACTIONS) and len(agent_a.motion.actions) >= 10  # type: ignore[union-attr]
    cfg = RandomWalkConfig()
    allowed = {cfg.command(a) for a in ACTIONS}
    assert set(robot.commands) <= allowed
    # each action runs open loop: 0.25 m at 0.3 m/s is 8 ticks of 0.1 s, 30 deg at 1 rad/s is 5 ticks
    runs = [(cmd, len(list(group))) for cmd, group in itertools.groupby(robot.commands)]
    for cmd, n in runs[:-1]:
        assert n % (8 if cmd.linear_mps > 0.0 else 5) == 0


def test_random_walk_backs_off_on_bumper_and_still_declares_found() -> None:
    robot = CommandLog(wall_depth_m=3.0, bumper_ticks=(3,))
    agent, _, _ = make("random_walk", robot=robot, seed=1)
    agent.step()
    assert VelocityCommand(-0.1, 0.0) in robot.commands
    close = CommandLog(wall_depth_m=0.8)
    agent, _, _ = make("random_walk", lambda i: ("tv",), robot=close, seed=1)
    statuses = [agent.step() for _ in range(2)]
    assert statuses[1].found_now == ("tv",) and statuses[1].done and statuses[1].stop_reason is StopReason.ALL_FOUND


def _explored(method: str) -> FinderAgent:
    agent, _, _ = make(method, lambda i: ("sofa", "chair"), targets=("tv", "bed"))
    assert isinstance(agent, FinderAgent)
    agent.step()
    return agent


@pytest.mark.slow
def test_ablations_differ_exactly_as_their_switches_say() -> None:
    full, no_sto, no_oto = (_explored(m) for m in ("finder", "finder_no_sto", "finder_no_oto"))
    win = full.maps.occupancy.explored_window()
    assert win is not None
    rng = np.random.default_rng(0)
    sto = np.zeros((2, *SPEC.shape), dtype=np.float32)
    rs, cs = slice(win.row0, win.row0 + win.rows), slice(win.col0, win.col0 + win.cols)
    sto[:, rs, cs] = rng.uniform(0.0, 2.0, size=(2, win.rows, win.cols))
    sto[:, win.row0, win.col0] = 0.0  # the channel minimum is 0 whether or not the window covers the map
    for agent in (full, no_sto, no_oto):
        agent.maps.scene.values[...] = sto
        assert np.array_equal(agent.maps.semantic.evidence, full.maps.semantic.evidence)
    expected_sto = sto[0] / sto[0].max() + sto[1] / sto[1].max()
    np.testing.assert_allclose(no_oto.maps.unified(), expected_sto, atol=1e-5)
    oto_only = no_sto.maps.unified()
    assert oto_only.max() > 0.0  # the detected sofa and chair make OtO evidence
    np.testing.assert_allclose(full.maps.unified(), expected_sto + oto_only, atol=1e-5)


def test_oracle_visits_the_waypoints_in_order_and_declares_found_on_arrival() -> None:
    grid = OccupancyGrid(SPEC, np.zeros(SPEC.shape, dtype=np.int8))
    waypoints = [("sofa", (2.0, 0.0)), ("tv", (2.0, 2.0)), ("bed", (0.0, 2.5))]
    agent, robot, nav = make("oracle", targets=("tv", "sofa", "bed"), oracle_waypoints=waypoints, oracle_grid=grid)
    assert isinstance(agent, OracleAgent)
    for _ in range(100):
        status = agent.step()
        if status.done:
            break
    assert status.done and status.stop_reason is StopReason.ALL_FOUND
    assert nav.goals == [xy for _, xy in waypoints]
    assert [f.label for f in agent.found] == ["sofa", "tv", "bed"]
    for f, (_, xy) in zip(agent.found, waypoints, strict=True):
        assert math.dist((f.robot_pose.x_m, f.robot_pose.y_m), xy) < 0.25
    assert robot.ticks < 100 * 4


def test_oracle_without_a_grid_maps_its_own_depth() -> None:
    agent, _, nav = make("oracle", oracle_waypoints=[("tv", (1.0, 0.0))])
    assert isinstance(agent, OracleAgent) and agent.maps is not None
    agent.step()
    assert agent.maps.occupancy.explored_window() is not None and nav.goals == [(1.0, 0.0)]
