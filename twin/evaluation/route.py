"""The optimal route of an episode: ``l`` of MSPL (paper Eq. 7) and the Oracle's waypoints, in one search.

From the start, visit one instance of every target (no return), minimised over the target order
and the instance chosen for each target, on the ground-truth costmap (the map inflated by the
robot's planner inflation) with 8-connected geodesics (:mod:`finder.planning.geodesic`). A visit
ends at the cell of the instance's goal region (:func:`twin.evaluation.found.goal_region`) that is
geodesically nearest the previous point, so each leg into a region is exact and the route is
exact over orders and instances under that rule.

Two searches give the same length: brute force over target orders and instance choices for
K <= 6 (``BRUTE_FORCE_MAX_TARGETS``), and beyond that a Held-Karp-style dynamic programme over
(visited target set, entry cell), which merges the sequences that reach the same state. Legs are
memoised, so each geodesic field is computed once per cell it starts from.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from finder.errors import FinderError
from finder.planning.costmap import Costmap
from finder.planning.geodesic import geodesic_distance_field_m
from twin.evaluation.found import goal_region
from worlds.model import World

XY = tuple[float, float]
RC = tuple[int, int]
BoolArray = NDArray[np.bool_]
Solver = Literal["auto", "brute", "dp"]

BRUTE_FORCE_MAX_TARGETS = 6
DP_MAX_TARGETS = 12  # 2^12 target sets: beyond this the exact search is not practical


@dataclass(frozen=True)
class OptimalRoute:
    waypoints: tuple[tuple[str, XY], ...]  # (target label, approach point) in visiting order
    instance_ids: tuple[str, ...]  # the chosen instance of each waypoint
    length_m: float  # geodesic length of the route: l of MSPL


class _Legs:
    """Memoised legs: from a cell into an instance's goal region -> (geodesic metres, entry cell)."""

    def __init__(self, costmap: Costmap, regions: Sequence[Sequence[tuple[str, BoolArray]]]) -> None:
        self._costmap = costmap
        self.regions = regions  # per target: (instance id, goal region) of its reachable instances
        self._fields: dict[RC, NDArray[np.float64]] = {}
        self._legs: dict[tuple[RC, int, int], tuple[float, RC]] = {}

    def field(self, rc: RC) -> NDArray[np.float64]:
        if rc not in self._fields:
            self._fields[rc] = geodesic_distance_field_m(self._costmap, rc)
        return self._fields[rc]

    def __call__(self, rc: RC, target: int, instance: int) -> tuple[float, RC]:
        key = (rc, target, instance)
        if key not in self._legs:
            f = np.where(self.regions[target][instance][1], self.field(rc), np.inf)
            flat = int(np.argmin(f))
            self._legs[key] = (float(f.flat[flat]), (flat // f.shape[1], flat % f.shape[1]))
        return self._legs[key]


Visit = tuple[int, int, RC]  # (target index, instance index, entry cell)


def optimal_route(
    world: World, costmap: Costmap, start_xy: XY, targets: Sequence[str], success_distance_m: float,
    solver: Solver = "auto",
) -> OptimalRoute:
    """The optimal route (see the module docstring); a target with no reachable instance is a FinderError."""
    start_rc = _start_cell(costmap, start_xy)
    labels = list(dict.fromkeys(targets))
    if not labels:
        return OptimalRoute((), (), 0.0)
    regions: list[list[tuple[str, BoolArray]]] = []
    legs = _Legs(costmap, regions)
    reach = legs.field(start_rc)
    for label in labels:
        found = [(o.instance_id, goal_region(costmap, o, success_distance_m)) for o in world.objects
                 if o.category == label]
        found = [(i, r) for i, r in found if np.isfinite(reach[r]).any()]
        if not found:
            raise FinderError(f"target {label!r} has no instance reachable from {start_xy}")
        regions.append(found)
    if solver == "auto":
        solver = "brute" if len(labels) <= BRUTE_FORCE_MAX_TARGETS else "dp"
    if solver == "brute":
        length, visits = _brute_force(legs, start_rc, len(labels))
    elif solver == "dp":
        if len(labels) > DP_MAX_TARGETS:
            raise FinderError(f"the optimal route over {len(labels)} targets needs 2^{len(labels)} states; "
                              f"at most {DP_MAX_TARGETS} targets")
        length, visits = _dynamic_programme(legs, start_rc, len(labels))
    else:
        raise FinderError(f"unknown route solver {solver!r}; expected 'auto', 'brute' or 'dp'")
    if not math.isfinite(length):
        raise FinderError(f"no route from {start_xy} visits every target of {labels}")
    waypoints = []
    for k, _i, rc in visits:
        x, y = costmap.spec.cell_to_world(*rc)
        waypoints.append((labels[k], (float(x), float(y))))
    ids = tuple(regions[k][i][0] for k, i, _rc in visits)
    return OptimalRoute(tuple(waypoints), ids, length)


def _brute_force(legs: _Legs, start_rc: RC, n_targets: int) -> tuple[float, tuple[Visit, ...]]:
    """Every order and instance choice; a partial sum already >= the best is cut short."""
    best: tuple[float, tuple[Visit, ...]] = (math.inf, ())
    for order in itertools.permutations(range(n_targets)):
        for choice in itertools.product(*(range(len(legs.regions[k])) for k in order)):
            total, here = 0.0, start_rc
            visits: list[Visit] = []
            for k, i in zip(order, choice, strict=True):
                d, here = legs(here, k, i)
                total += d
                visits.append((k, i, here))
                if total >= best[0]:
                    break
            else:
                if total < best[0]:
                    best = (total, tuple(visits))
    return best


def _dynamic_programme(legs: _Legs, start_rc: RC, n_targets: int) -> tuple[float, tuple[Visit, ...]]:
    """Best cost of each (visited target set, entry cell): the future of a route depends on nothing else.

    A set's states come only from its subsets, which are smaller numbers, so ascending order works."""
    states: list[dict[RC, tuple[float, tuple[Visit, ...]]]] = [{} for _ in range(1 << n_targets)]
    states[0][start_rc] = (0.0, ())
    for mask in range(1 << n_targets):
        for here, (cost, visits) in states[mask].items():
            for k in range(n_targets):
                if mask & (1 << k):
                    continue
                for i in range(len(legs.regions[k])):
                    d, entry = legs(here, k, i)
                    total, nxt = cost + d, states[mask | (1 << k)]
                    if total < nxt.get(entry, (math.inf, ()))[0]:
                        nxt[entry] = (total, (*visits, (k, i, entry)))
    final = states[(1 << n_targets) - 1]
    return min(final.values(), key=lambda s: s[0], default=(math.inf, ()))


def _start_cell(costmap: Costmap, start_xy: XY) -> RC:
    """The start's cell, or the nearest traversable cell (Euclidean) if the start is inside inflation."""
    r, c = (int(v) for v in costmap.spec.world_to_cell(start_xy[0], start_xy[1]))
    if costmap.spec.contains_cell(r, c) and not costmap.blocked[r, c]:
        return r, c
    rows, cols = np.nonzero(~costmap.blocked)
    if rows.size == 0:
        raise FinderError("the costmap has no traversable cell")
    k = int(np.argmin((rows - r) ** 2 + (cols - c) ** 2))
    return int(rows[k]), int(cols[k])
