"""The episode sampler: a start pose, the instances reachable from it, and the targets, drawn from a world.

Every draw takes its own ``np.random.Generator`` (the scene's seed streams), so the same seeds give
the same episode. A start is a free cell of the largest connected free area with at least
``clearance_m`` to the nearest obstacle of the ground-truth costmap, with a uniform heading. An
instance is reachable when some cell of its goal region (:func:`twin.evaluation.found.goal_region`)
is geodesically reachable from the start; targets are drawn, without replacement and uniformly,
from the categories of the pool that have a reachable instance. A point-goal trial's start and goal
are free cells whose geodesic distance lies in a band (8-15 m: different rooms of a house).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
from scipy import ndimage

from finder.errors import ConfigError
from finder.planning.costmap import Costmap
from finder.planning.geodesic import geodesic_distance_field_m
from finder.types import Pose2D
from twin.evaluation.found import goal_region
from worlds.model import World

Reachable = dict[str, tuple[int, ...]]  # category -> indices in world.objects with a reachable goal region


def free_start_cell(costmap: Costmap, clearance_m: float, rng: np.random.Generator) -> tuple[int, int]:
    """A uniformly drawn cell of the largest free area with ``clearance_m`` to the nearest obstacle."""
    ok = ~costmap.blocked & (costmap.clearance_m >= clearance_m)
    labels, n = ndimage.label(ok)
    if n == 0:
        raise ConfigError(f"the world has no free start cell with {clearance_m} m of clearance")
    biggest = int(np.argmax(np.bincount(labels.ravel())[1:])) + 1
    rows, cols = np.nonzero(labels == biggest)
    k = int(rng.integers(rows.size))
    return int(rows[k]), int(cols[k])


def draw_start(costmap: Costmap, clearance_m: float, rng: np.random.Generator) -> Pose2D:
    row, col = free_start_cell(costmap, clearance_m, rng)
    x, y = costmap.spec.cell_to_world(row, col)
    return Pose2D(float(x), float(y), float(rng.uniform(-math.pi, math.pi)))


def reachable_instances(world: World, costmap: Costmap, start: Pose2D, success_distance_m: float) -> Reachable:
    start_rc = tuple(int(v) for v in costmap.spec.world_to_cell(start.x_m, start.y_m))
    reach = geodesic_distance_field_m(costmap, start_rc)  # type: ignore[arg-type]
    out: dict[str, list[int]] = {}
    for i, obj in enumerate(world.objects):
        if np.isfinite(reach[goal_region(costmap, obj, success_distance_m)]).any():
            out.setdefault(obj.category, []).append(i)
    return {k: tuple(v) for k, v in out.items()}


def draw_targets(
    reachable: Mapping[str, tuple[int, ...]], n_targets: int, targets: Sequence[str] | None, pool: Sequence[str] | None,
    rng: np.random.Generator, world_name: str,
) -> tuple[str, ...]:
    """The given ``targets`` (each must be reachable), or ``n_targets`` drawn from the reachable ``pool``
    categories (any category when ``pool`` is None)."""
    if targets is not None:
        missing = [t for t in targets if not reachable.get(t)]
        if missing:
            raise ConfigError(f"targets {missing} have no reachable instance in {world_name}")
        return tuple(targets)
    names = sorted(c for c, idx in reachable.items() if idx and (pool is None or c in pool))
    if len(names) < n_targets:
        raise ConfigError(f"{world_name} has only {len(names)} reachable target categories {names}, "
                          f"{n_targets} asked")
    picks = rng.choice(len(names), size=n_targets, replace=False)
    return tuple(names[int(i)] for i in picks)


def draw_point_goal(
    costmap: Costmap, rng: np.random.Generator, min_m: float, max_m: float, attempts: int = 40
) -> tuple[Pose2D, tuple[float, float], float] | None:
    """A start pose, a goal point and their geodesic distance in ``[min_m, max_m]``: a uniform free start
    cell with some free cell in the band (up to ``attempts`` tries), then a uniform goal cell of the band
    and a uniform heading; None when no try has one."""
    free_r, free_c = np.nonzero(~costmap.blocked)
    for _ in range(attempts):
        k = int(rng.integers(free_r.size))
        start_rc = (int(free_r[k]), int(free_c[k]))
        field = geodesic_distance_field_m(costmap, start_rc)
        ok = (field >= min_m) & (field <= max_m)
        if not ok.any():
            continue
        rows, cols = np.nonzero(ok)
        j = int(rng.integers(rows.size))
        sx, sy = costmap.spec.cell_to_world(*start_rc)
        gx, gy = costmap.spec.cell_to_world(int(rows[j]), int(cols[j]))
        start = Pose2D(float(sx), float(sy), float(rng.uniform(-math.pi, math.pi)))
        return start, (float(gx), float(gy)), float(field[rows[j], cols[j]])
    return None
