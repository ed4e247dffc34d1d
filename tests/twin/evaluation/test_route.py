"""The optimal route (l of MSPL, the Oracle's waypoints): hand-computed lengths, and both searches against an
independent brute force (its own Dijkstra on the grid, every order and instance choice)."""

from __future__ import annotations

import heapq
import itertools
import math

import numpy as np
import pytest

from finder.errors import FinderError
from finder.mapping.grid import GridSpec, OccupancyGrid
from finder.planning.costmap import Costmap, CostmapConfig, build_costmap
from twin.evaluation.found import footprint_distance_m, goal_region
from twin.evaluation.route import optimal_route
from worlds.model import ObjectPose, PlacedObject, World

SPEC = GridSpec.from_bounds(0.0, 0.0, 8.0, 4.0, 0.1)


def _obj(iid: str, category: str, x: float, y: float, size: float = 0.4) -> PlacedObject:
    return PlacedObject(iid, category, "box", ObjectPose(x, y, 0.0), (size, size, 0.5), "r0")


def _costmap() -> Costmap:
    data = np.zeros(SPEC.shape, dtype=np.int8)
    data[0, :] = data[-1, :] = data[:, 0] = data[:, -1] = 100
    data[:30, 40] = 100  # a wall at x = 4 m with a gap at the top (y > 3 m)
    return build_costmap(OccupancyGrid(SPEC, data), CostmapConfig(inflation_radius_m=0.2))


WORLD = World((), (), (), (
    _obj("tv_far", "tv", 7.0, 1.0), _obj("tv_near", "tv", 1.0, 3.0), _obj("sofa", "sofa", 3.0, 1.0),
    _obj("bed", "bed", 6.5, 3.0),
))


def test_corridor_length_by_hand() -> None:
    """A free 1-cell-wide corridor along x at 1 m cells, start x = 0.5, success distance 1 m. A 0.2 m box at
    x = 6.5 is entered at the first cell within 1 m of its footprint, x = 5.5 (5 m); a box at x = 2.5 at
    x = 1.5. Bed first: 1 + 4 = 5 m; TV first: 5 + 2 (back to x = 3.5) = 7 m."""
    spec = GridSpec.from_bounds(0.0, 0.0, 10.0, 1.0, 1.0)
    costmap = build_costmap(OccupancyGrid(spec, np.zeros(spec.shape, dtype=np.int8)),
                            CostmapConfig(inflation_radius_m=0.0))
    world = World((), (), (), (_obj("a", "tv", 6.5, 0.5, 0.2), _obj("b", "bed", 2.5, 0.5, 0.2)))
    route = optimal_route(world, costmap, (0.5, 0.5), ("tv", "bed"), 1.0)
    assert route.length_m == pytest.approx(5.0)
    assert route.instance_ids == ("b", "a")
    assert [xy for _label, xy in route.waypoints] == [(1.5, 0.5), (5.5, 0.5)]
    assert optimal_route(world, costmap, (0.5, 0.5), ("tv",), 1.0).length_m == pytest.approx(5.0)
    assert optimal_route(world, costmap, (0.5, 0.5), (), 1.0).length_m == 0.0


def _dijkstra(free: np.ndarray, start: tuple[int, int], resolution_m: float) -> dict[tuple[int, int], float]:
    """8-connected shortest paths; a diagonal step needs both side cells free (the planner's rule)."""
    h, w = free.shape
    dist = {start: 0.0}
    heap = [(0.0, start)]
    while heap:
        d, (r, c) = heapq.heappop(heap)
        if d > dist[(r, c)]:
            continue
        for dr, dc in itertools.product((-1, 0, 1), repeat=2):
            rr, cc = r + dr, c + dc
            if (dr, dc) == (0, 0) or not (0 <= rr < h and 0 <= cc < w) or not free[rr, cc]:
                continue
            if dr and dc and not (free[r + dr, c] and free[r, c + dc]):
                continue
            nd = d + (math.sqrt(2.0) if dr and dc else 1.0) * resolution_m
            if nd < dist.get((rr, cc), math.inf):
                dist[(rr, cc)] = nd
                heapq.heappush(heap, (nd, (rr, cc)))
    return dist


def _brute_force_length(world: World, costmap: Costmap, start_xy: tuple[float, float], targets: tuple[str, ...],
                        success_m: float) -> float:
    """Every order and instance choice; each visit enters its region at the nearest cell (lowest index on ties)."""
    free = ~costmap.blocked
    spec = costmap.spec
    start = tuple(int(v) for v in spec.world_to_cell(*start_xy))
    regions = {t: [np.argwhere(goal_region(costmap, o, success_m)) for o in world.objects if o.category == t]
               for t in targets}
    best = math.inf
    for order in itertools.permutations(targets):
        for choice in itertools.product(*(range(len(regions[t])) for t in order)):
            total, here = 0.0, start
            for t, i in zip(order, choice, strict=True):
                dist = _dijkstra(free, here, spec.resolution_m)  # type: ignore[arg-type]
                d, cell = min(((dist.get((int(r), int(c)), math.inf), (int(r), int(c))) for r, c in regions[t][i]))
                total += d
                here = cell
            best = min(best, total)
    return best


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(4))
def test_both_searches_equal_an_independent_brute_force(seed: int) -> None:
    rng = np.random.default_rng(seed)
    spec = GridSpec.from_bounds(0.0, 0.0, 3.0, 2.0, 0.1)
    data = np.zeros(spec.shape, dtype=np.int8)
    data[rng.integers(0, spec.shape[0], 25), rng.integers(0, spec.shape[1], 25)] = 100  # scattered clutter
    data[:12, 15] = 100  # a wall with a gap at the top
    costmap = build_costmap(OccupancyGrid(spec, data), CostmapConfig(inflation_radius_m=0.0))
    cats = ("tv", "bed", "sofa")
    objects = tuple(_obj(f"{c}{j}", c, float(rng.uniform(0.2, 2.8)), float(rng.uniform(0.2, 1.8)), 0.1)
                    for c in cats for j in range(2))
    world = World((), (), (), objects)
    free_cells = np.argwhere(~costmap.blocked)
    r, c = free_cells[int(rng.integers(len(free_cells)))]
    start = tuple(float(v) for v in spec.cell_to_world(int(r), int(c)))
    expected = _brute_force_length(world, costmap, start, cats, 0.3)  # type: ignore[arg-type]
    brute = optimal_route(world, costmap, start, cats, 0.3, solver="brute")  # type: ignore[arg-type]
    dp = optimal_route(world, costmap, start, cats, 0.3, solver="dp")  # type: ignore[arg-type]
    assert brute.length_m == pytest.approx(expected, abs=1e-9)
    assert dp.length_m == pytest.approx(expected, abs=1e-9)


def test_route_waypoints_lie_in_the_chosen_instances_success_regions() -> None:
    costmap = _costmap()
    route = optimal_route(WORLD, costmap, (1.0, 1.0), ("tv", "sofa", "bed"), 1.0)
    assert route.instance_ids[:2] in (("tv_near", "sofa"), ("sofa", "tv_near")) and route.instance_ids[2] == "bed"
    objects = {o.instance_id: o for o in WORLD.objects}
    for (label, (x, y)), iid in zip(route.waypoints, route.instance_ids, strict=True):
        assert objects[iid].category == label
        assert float(footprint_distance_m(objects[iid], x, y)) <= 1.0 + 1e-9
        assert costmap.is_free_xy(x, y)
    dp = optimal_route(WORLD, costmap, (1.0, 1.0), ("tv", "sofa", "bed"), 1.0, solver="dp")
    assert dp.length_m == pytest.approx(route.length_m, abs=1e-9)


def test_missing_target_is_an_error() -> None:
    with pytest.raises(FinderError, match="'plant'"):
        optimal_route(WORLD, _costmap(), (1.0, 1.0), ("tv", "plant"), 1.0)
