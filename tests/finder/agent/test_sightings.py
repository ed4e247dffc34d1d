"""Far sightings (opt-in): a target seen beyond the depth range, as a bearing and the frontier on its way."""

from __future__ import annotations

import math

import numpy as np
import pytest

from finder.agent.frontier_selection import FrontierSelector, UnifiedValueScorer
from finder.agent.search import FinderAgent
from finder.agent.sightings import (
    Sighting,
    SightingConfig,
    SightingMemory,
    bearing_rad,
    far_sighting,
    first_obstacle_m,
    frontier_along,
)
from finder.agent.state import AgentConfig, AgentPhase
from finder.geometry import R_BODY_OPTICAL, make_transform, rot_z
from finder.mapping.grid import OCCUPIED, GridSpec, OccupancyGrid
from finder.types import Detection, RgbdFrame
from tests.finder.agent.fakes import (
    INTR,
    KinematicRobot,
    RecordingNavigator,
    ScriptedDetector,
    StubMaps,
    ZeroScorer,
    frontier,
)

SPEC = GridSpec(-5.0, -5.0, 0.1, 100, 100)  # 10 m x 10 m, the robot at its centre


def frame_at(yaw_rad: float, max_range_m: float = 4.0) -> RgbdFrame:
    T = make_transform(rot_z(yaw_rad) @ R_BODY_OPTICAL, (0.0, 0.0, 0.3))
    h, w = INTR.height_px, INTR.width_px
    return RgbdFrame(0.0, np.zeros((h, w, 3), np.uint8), np.zeros((h, w), np.float32), INTR, T, 0.8, max_range_m)


def column_mask(*cols: int) -> np.ndarray:
    mask = np.zeros((INTR.height_px, INTR.width_px), dtype=bool)
    mask[8:16, list(cols)] = True
    return mask


def open_grid() -> OccupancyGrid:
    return OccupancyGrid(SPEC, np.zeros(SPEC.shape, dtype=np.int8))


def grid_with_wall_at(x_m: float) -> OccupancyGrid:
    data = np.zeros(SPEC.shape, dtype=np.int8)
    col = round((x_m - SPEC.origin_x_m) / SPEC.resolution_m)
    data[:, col : col + 2] = OCCUPIED
    return OccupancyGrid(SPEC, data)


def test_the_bearing_is_the_ray_through_the_masks_median_column() -> None:
    # 32 px wide, 57 deg: cx = 15.5, fx = 16 / tan(28.5 deg); image right is the robot's right (-y).
    assert bearing_rad(frame_at(0.0), column_mask(15, 16)) == pytest.approx(0.0, abs=1e-12)
    fx = 16.0 / math.tan(math.radians(28.5))
    assert bearing_rad(frame_at(0.0), column_mask(31)) == pytest.approx(-math.atan(15.5 / fx))
    assert bearing_rad(frame_at(math.pi / 2), column_mask(0, 31)) == pytest.approx(math.pi / 2)


def test_the_ray_stops_at_the_first_occupied_cell_or_the_range() -> None:
    assert first_obstacle_m(open_grid(), (0.0, 0.0), 0.0, 4.0) == pytest.approx(4.0)
    assert first_obstacle_m(grid_with_wall_at(2.0), (0.0, 0.0), 0.0, 4.0) == pytest.approx(1.95, abs=0.06)
    assert first_obstacle_m(open_grid(), (0.0, 0.0), math.pi, 8.0) == pytest.approx(5.0, abs=0.06)  # map edge


def test_a_far_sighting_needs_a_bearing_clear_of_the_map_for_a_while() -> None:
    det = Detection("sofa", 0.9, (15, 8, 17, 16), column_mask(15, 16))
    config = SightingConfig(follow=True)  # at least 1 m to drive and 0.5 m to stand off
    far = far_sighting(frame_at(0.0), det, open_grid(), config)
    assert far is not None and far.label == "sofa" and far.origin_xy_m == (0.0, 0.0)
    assert far.bearing_rad == pytest.approx(0.0, abs=1e-12)
    assert far_sighting(frame_at(0.0), det, grid_with_wall_at(2.0), config) is not None
    assert far_sighting(frame_at(0.0), det, grid_with_wall_at(1.2), config) is None  # not far: something is in front
    one_px = np.zeros_like(det.mask)
    one_px[8, 15] = True
    sliver = Detection("sofa", 0.9, (15, 8, 16, 9), one_px)
    assert far_sighting(frame_at(0.0), sliver, open_grid(), config) is None  # one pixel gives no bearing


def test_the_frontier_on_the_way_is_the_one_nearest_the_ray_ahead() -> None:
    ahead = Sighting("sofa", (0.0, 0.0), 0.0, 0.0)  # looking along +x
    near_ray, off_ray, behind = frontier(3.0, 0.4, 0.0), frontier(2.0, 1.5, 0.9), frontier(-2.0, 0.0, 0.9)
    assert frontier_along(ahead, [off_ray, behind, near_ray], max_offset_m=1.0) is near_ray
    assert frontier_along(ahead, [off_ray, behind], max_offset_m=1.0) is None
    diagonal = Sighting("sofa", (1.0, 1.0), math.pi / 4, 0.0)  # offset of (3, 2) from its ray: 1 / sqrt(2)
    assert frontier_along(diagonal, [frontier(3.0, 2.0, 0.0)], max_offset_m=0.7) is None
    assert frontier_along(diagonal, [frontier(3.0, 2.0, 0.0)], max_offset_m=0.71) is not None


def test_the_memory_follows_the_freshest_live_sighting_to_a_frontier_not_given_up() -> None:
    memory = SightingMemory(SightingConfig(follow=True, memory_s=10.0, reject_radius_m=1.0))
    east, north = frontier(3.0, 0.0, 0.0), frontier(0.0, 3.0, 0.0)
    memory.observe(Sighting("sofa", (0.0, 0.0), 0.0, stamp_s=1.0))
    memory.observe(Sighting("tv", (0.0, 0.0), math.pi / 2, stamp_s=2.0))
    assert memory.goal(["sofa", "tv"], [east, north], now_s=5.0) == ("tv", north)
    assert memory.goal(["sofa", "tv"], [east], now_s=5.0) == ("sofa", east)  # no frontier on the tv's way
    assert memory.goal(["sofa"], [east, north], now_s=11.5) is None  # not renewed for 10.5 s
    memory.reject((0.2, 3.4))
    assert memory.goal(["sofa", "tv"], [east, north], now_s=5.0) == ("sofa", east)
    memory.forget("sofa")
    assert memory.goal(["sofa", "tv"], [east, north], now_s=5.0) is None


def make_agent(follow: bool) -> tuple[FinderAgent, RecordingNavigator]:
    robot = KinematicRobot(wall_depth_m=0.0)  # no depth return anywhere: the tv is seen, never located
    above_horizon = np.zeros((24, 32), dtype=bool)  # (below it, with no depth, it would be too near)
    above_horizon[2:10, 12:20] = True
    nav = RecordingNavigator()
    config = AgentConfig(look_around_rad=0.0, sightings=SightingConfig(follow=follow))
    agent = FinderAgent(
        robot, ScriptedDetector(lambda i: ("tv",), mask=above_horizon), ZeroScorer(),
        StubMaps([frontier(-3.0, 1.0, 0.7), frontier(4.0, 0.2, 0.1)]), nav,  # type: ignore[arg-type]
        FrontierSelector(UnifiedValueScorer()), ("tv",), config,
    )
    return agent, nav


def test_an_agent_following_sightings_heads_for_the_frontier_on_the_way_and_finder_for_the_best() -> None:
    agent, nav = make_agent(follow=True)
    status = agent.step()
    assert status.phase is AgentPhase.TO_SIGHTING and status.goal is not None and status.goal.label == "tv"
    assert nav.goals == [(4.0, 0.2)]  # on the tv's bearing, though the frontier behind is worth more
    paper, paper_nav = make_agent(follow=False)
    assert paper.step().phase is AgentPhase.TO_FRONTIER and paper_nav.goals == [(-3.0, 1.0)]


def test_a_sightings_frontier_reached_in_vain_is_not_followed_again() -> None:
    agent, nav = make_agent(follow=True)
    for _ in range(60):  # 4 m at 0.3 m/s: about 35 decisions; then the tv, "seen" in every frame, points back
        agent.step()
    assert nav.goals[0] == (4.0, 0.2) and (4.0, 0.2) not in nav.goals[1:]
    assert agent.selector.blacklist == ((4.0, 0.2),)  # banned as a frontier too
    assert agent.goal is not None and agent.goal.xy_m == (-3.0, 1.0)
