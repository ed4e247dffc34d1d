"""Planning benchmark: time per query (median, p95) for OMPL and A* on 20 x 20 m houses at
5 cm, length ratio to the grid geodesic, and the dynamic-window controller's cost per tick.

Run: ``.venv/bin/python benchmarks/bench_planning.py [--queries N]``. Prints numbers only.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from finder.planning.astar import AStarPlanner
from finder.planning.costmap import Costmap, build_costmap
from finder.planning.dwa import DynamicWindowController
from finder.planning.geodesic import geodesic_distance_field_m
from finder.planning.ompl_planner import OmplConfig, OmplPlanner
from finder.planning.result import GlobalPlanner, PlanSuccess
from finder.types import Pose2D
from tests.finder.planning.synthetic_houses import make_house, random_free_point

Query = tuple[Costmap, tuple[float, float], tuple[float, float], float]


def _queries(n: int) -> list[Query]:
    rng = np.random.default_rng(7)
    out: list[Query] = []
    house = 0
    while len(out) < n:
        costmap = build_costmap(make_house(np.random.default_rng(500 + house), size_m=20.0, furniture=12))
        house += 1
        free = ~costmap.blocked
        for _ in range(5):
            s, g = random_free_point(rng, free, costmap.spec), random_free_point(rng, free, costmap.spec)
            r, c = costmap.spec.world_to_cell(*s)
            geo = float(geodesic_distance_field_m(costmap, (int(r), int(c)))[costmap.spec.world_to_cell(*g)])
            if math.isfinite(geo) and geo > 2.0:
                out.append((costmap, s, g, geo))
    return out[:n]


def _bench(name: str, planner: GlobalPlanner, queries: list) -> None:
    times, ratios, fails = [], [], 0
    for costmap, s, g, geo in queries:
        result = planner.plan(costmap, s, g)
        times.append(result.planning_time_s)
        if isinstance(result, PlanSuccess):
            ratios.append(result.length_m / geo)
        else:
            fails += 1
    t = np.array(times) * 1e3
    r = np.array(ratios)
    print(
        f"{name:28s} n={len(queries)} time median {np.median(t):7.1f} ms  p95 {np.percentile(t, 95):7.1f} ms  "
        f"failures {fails}  length/geodesic median {np.median(r):.3f} max {r.max():.3f}"
    )


def _bench_controller(queries: list) -> None:
    ctrl = DynamicWindowController()
    planner = AStarPlanner()
    costs = []
    for costmap, s, g, _ in queries[:10]:
        result = planner.plan(costmap, s, g)
        if not isinstance(result, PlanSuccess):
            continue
        pose = Pose2D(s[0], s[1], 0.0)
        for _ in range(50):
            t0 = time.perf_counter()
            ctrl.compute(pose, 0.2, 0.1, result.path_xy_m, costmap)
            costs.append(time.perf_counter() - t0)
    c = np.array(costs) * 1e3
    print(f"{'DWA controller tick':28s} n={len(c)} median {np.median(c):.3f} ms  p95 {np.percentile(c, 95):.3f} ms")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--queries", type=int, default=40)
    args = parser.parse_args()
    queries = _queries(args.queries)
    _bench("A* (shortcut)", AStarPlanner(), queries)
    for name in ("rrtconnect", "prmstar"):
        cfg = OmplConfig(planner=name, time_budget_s=1.0)
        _bench(f"OMPL {name} (1 s budget)", OmplPlanner(cfg, np.random.default_rng(0)), queries)
    _bench_controller(queries)


if __name__ == "__main__":
    main()
