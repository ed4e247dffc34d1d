"""Global planner on the PyPI ``ompl`` 2.x bindings (nanobind).

A 2D real-vector state space over the map bounds; the state validity checker looks up the
inflated costmap; the motion validator checks every segment *exactly* (supercover cells), so
no planner edge, shortcut or B-spline step can cross a one-cell wall or graze a corner. The raw
solution is simplified by OMPL and then string-pulled on a densified copy.

Determinism: each query seeds OMPL's process-wide RNG from the injected ``np.random.Generator``
right before building the problem, and the simplifier's budget is counted in its termination checks,
not in seconds, so the same generator state gives the same path however loaded the machine is (for
the first-solution planner, unless a query runs out of its time budget; asymptotically optimal
planners stop on a wall-clock budget and are reproducible only in their first solution).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
import ompl.base as ob
import ompl.geometric as og
import ompl.util as ou
from scipy import ndimage

from finder.errors import ConfigError
from finder.mapping.grid import OccupancyGrid
from finder.planning.costmap import Costmap, CostmapConfig, as_costmap
from finder.planning.endpoints import EndpointFailure, resolve_endpoints
from finder.planning.lines import densify, first_blocked_segment, segment_is_free, shortcut_path
from finder.planning.result import (
    XY,
    FloatArray,
    PlanFailure,
    PlanFailureReason,
    PlanResult,
    PlanSuccess,
    as_xy,
    polyline_length_m,
)
from finder.types import Pose2D

# AORRTC is left out: in ompl 2.0.1 it segfaulted on 20 m house queries with this setup.
OmplPlannerName = Literal["rrtconnect", "rrtstar", "informed_rrtstar", "bitstar", "prmstar"]
_PLANNERS: dict[str, str] = {
    "rrtconnect": "RRTConnect",
    "rrtstar": "RRTstar",
    "informed_rrtstar": "InformedRRTstar",
    "bitstar": "BITstar",
    "prmstar": "PRMstar",
}
_FIRST_SOLUTION = frozenset({"rrtconnect"})


@dataclass(frozen=True)
class OmplConfig:
    costmap: CostmapConfig = field(default_factory=CostmapConfig)
    planner: OmplPlannerName = "rrtconnect"
    time_budget_s: float = 1.0  # per query; AO planners use all of it, RRT-Connect stops at a solution
    simplify_checks: int = 64  # the simplifier's budget in termination checks (a fixed amount of work), not seconds
    runs: int = 3  # RRT-Connect: independent trees, keep the shortest (guards against the long way round)
    run_checks: int = 10_000  # RRT-Connect: a run's budget in termination checks (a fixed amount of work), not seconds
    medial_fraction: float = 0.5  # PRM family: share of samples on the free-space medial axis
    range_m: float = 0.0  # longest tree edge (RRT family); 0 = OMPL's default (a fifth of the extent)
    validity_resolution_cells: float = 0.25  # state checks along edges, in cells (< 1 by construction)
    start_escape_m: float = 0.3
    goal_projection_m: float = 1.0
    quiet: bool = True  # silence OMPL's console output

    def __post_init__(self) -> None:
        if self.planner not in _PLANNERS:
            raise ConfigError(f"OmplConfig.planner must be one of {sorted(_PLANNERS)}, got {self.planner!r}")
        if not self.time_budget_s > 0.0:
            raise ConfigError(f"OmplConfig.time_budget_s must be positive, got {self.time_budget_s}")
        if self.simplify_checks < 0 or self.run_checks < 1 or self.runs < 1:
            raise ConfigError("OmplConfig needs simplify_checks >= 0, run_checks >= 1 and runs >= 1, got "
                              f"{self.simplify_checks}, {self.run_checks}, {self.runs}")
        if not 0.0 < self.validity_resolution_cells < 1.0:
            raise ConfigError(
                f"OmplConfig.validity_resolution_cells must be in (0, 1), got {self.validity_resolution_cells}"
            )


def _make_motion_validator(si: Any, costmap: Costmap) -> Any:
    class _SupercoverMotionValidator(ob.MotionValidator):
        def checkMotion(self, s1: Any, s2: Any) -> bool:
            return segment_is_free(costmap, np.array((s1[0], s1[1])), np.array((s2[0], s2[1])))

    return _SupercoverMotionValidator(si)


class _SamplerFactory:
    """Valid-state samplers drawing free cells, a share of them on the medial axis of free space
    (ridge of the clearance field), which puts samples in door gaps (used by the PRM family)."""

    def __init__(self, costmap: Costmap, rng: np.random.Generator, medial_fraction: float) -> None:
        free = ~costmap.blocked
        depth = ndimage.distance_transform_edt(free)
        ridge = free & (depth >= ndimage.maximum_filter(depth, size=3))
        self._free = np.flatnonzero(free)
        self._ridge = np.flatnonzero(ridge) if ridge.any() else self._free
        self._spec = costmap.spec
        self._blocked = costmap.blocked
        self._rng = rng
        self._medial_fraction = medial_fraction
        self.samplers: list[Any] = []  # OMPL holds them by raw pointer: keep them alive here

    def draw(self) -> tuple[float, float]:
        pool = self._ridge if self._rng.random() < self._medial_fraction else self._free
        r, c = divmod(int(pool[self._rng.integers(len(pool))]), self._spec.width_cells)
        jitter = self._rng.uniform(0.05, 0.95, size=2)
        res = self._spec.resolution_m
        return self._spec.origin_x_m + (c + jitter[0]) * res, self._spec.origin_y_m + (r + jitter[1]) * res

    def __call__(self, si: Any) -> Any:
        factory = self

        class _CellSampler(ob.ValidStateSampler):
            def sample(self, state: Any) -> bool:
                state[0], state[1] = factory.draw()
                return True

            def sampleNear(self, state: Any, near: Any, distance: float) -> bool:
                for _ in range(20):
                    x, y = (
                        near[0] + factory._rng.uniform(-distance, distance),
                        near[1] + factory._rng.uniform(-distance, distance),
                    )
                    r, c = factory._spec.world_to_cell(x, y)
                    if bool(factory._spec.contains_cell(r, c)) and not factory._blocked_at(int(r), int(c)):
                        state[0], state[1] = x, y
                        return True
                return False

        sampler = _CellSampler(si)
        self.samplers.append(sampler)
        return sampler

    def _blocked_at(self, r: int, c: int) -> bool:
        return bool(self._blocked[r, c])


def _state_checker(costmap: Costmap) -> Any:
    spec = costmap.spec
    blocked = costmap.blocked
    h, w = spec.shape

    def is_valid(state: Any) -> bool:
        c = int((state[0] - spec.origin_x_m) // spec.resolution_m)
        r = int((state[1] - spec.origin_y_m) // spec.resolution_m)
        return 0 <= r < h and 0 <= c < w and not blocked[r, c]

    return is_valid


class OmplPlanner:
    """:class:`GlobalPlanner` backed by OMPL; randomness from the injected generator."""

    def __init__(self, config: OmplConfig | None = None, rng: np.random.Generator | None = None) -> None:
        self.config = config or OmplConfig()
        self._rng = rng if rng is not None else np.random.default_rng(0)

    @property
    def name(self) -> str:
        return f"ompl-{self.config.planner}"

    def plan(self, grid: OccupancyGrid | Costmap, start: Pose2D | XY, goal: XY) -> PlanResult:
        t0 = time.perf_counter()
        start_xy, goal_xy = as_xy(start, "start"), as_xy(goal, "goal")
        costmap = as_costmap(grid, self.config.costmap)
        cfg = self.config
        ends = resolve_endpoints(costmap, start_xy, goal_xy, cfg.start_escape_m, cfg.goal_projection_m)
        if isinstance(ends, EndpointFailure):
            return PlanFailure(ends.reason, ends.message, time.perf_counter() - t0, self.name)
        spec = costmap.spec
        a = start_xy if not ends.start_projected else _centre(costmap, ends.start_rc)
        b = goal_xy if not ends.goal_projected else _centre(costmap, ends.goal_rc)
        raw = self._solve(costmap, a, b, t0 + cfg.time_budget_s)
        if isinstance(raw, PlanFailure):
            return raw
        candidates = [shortcut_path(costmap, densify(p, spec.resolution_m)) for p in raw]
        path = min(candidates, key=polyline_length_m)
        if first_blocked_segment(costmap, path) is not None:  # cannot happen with exact validators
            return PlanFailure(PlanFailureReason.NO_PATH, "simplified path hit an obstacle", _dt(t0), self.name)
        return PlanSuccess(
            path_xy_m=path,
            length_m=polyline_length_m(path),
            planning_time_s=_dt(t0),
            goal_xy_m=(float(path[-1, 0]), float(path[-1, 1])),
            goal_projected=ends.goal_projected,
            start_projected=ends.start_projected,
            planner=self.name,
        )

    def _solve(self, costmap: Costmap, a: XY, b: XY, deadline_s: float) -> list[FloatArray] | PlanFailure:
        cfg = self.config
        if cfg.quiet:
            ou.setLogLevel(ou.LOG_NONE)
        if segment_is_free(costmap, np.array(a), np.array(b)):
            return [np.array([a, b])]
        ou.RNG.setSeed(int(self._rng.integers(1, 2**31 - 1)))
        spec = costmap.spec
        space = ob.RealVectorStateSpace(2)
        bounds = ob.RealVectorBounds(2)
        bounds.setLow(0, spec.origin_x_m)
        bounds.setHigh(0, spec.max_x_m)
        bounds.setLow(1, spec.origin_y_m)
        bounds.setHigh(1, spec.max_y_m)
        space.setBounds(bounds)
        setup = og.SimpleSetup(space)
        si = setup.getSpaceInformation()
        setup.setStateValidityChecker(_state_checker(costmap))
        validator = _make_motion_validator(si, costmap)
        si.setMotionValidator(validator)
        extent = space.getMaximumExtent()
        si.setStateValidityCheckingResolution(cfg.validity_resolution_cells * spec.resolution_m / extent)
        samplers = _SamplerFactory(costmap, np.random.default_rng(self._rng.integers(2**63)), cfg.medial_fraction)
        if cfg.planner == "prmstar":
            si.setValidStateSamplerAllocator(samplers)
        s, g = space.allocState(), space.allocState()
        s[0], s[1] = a
        g[0], g[1] = b
        setup.setStartAndGoalStates(s, g)
        planner = getattr(og, _PLANNERS[cfg.planner])(si)
        if cfg.range_m > 0.0 and hasattr(planner, "setRange"):
            planner.setRange(cfg.range_m)
        setup.setPlanner(planner)
        first_solution = cfg.planner in _FIRST_SOLUTION
        found: list[FloatArray] = []
        for _ in range(cfg.runs if first_solution else 1):
            if time.perf_counter() >= deadline_s:
                break
            setup.clear()
            # A first-solution run stops on its own budget of checks (the same work at any load); the
            # query's time budget only guards against a machine too slow for it. AO planners use the time
            # (as a number: PRM grows its roadmap on a thread of its own, which must not call into Python).
            remaining_s = max(deadline_s - time.perf_counter(), 1e-3)
            status = setup.solve(_after_checks(cfg.run_checks, deadline_s) if first_solution else remaining_s)
            if bool(status) and setup.haveExactSolutionPath():
                if cfg.simplify_checks > 0:
                    setup.simplifySolution(_after_checks(cfg.simplify_checks))
                path = setup.getSolutionPath()
                found.append(
                    np.array([(path.getState(i)[0], path.getState(i)[1]) for i in range(path.getStateCount())])
                )
        if not found:
            msg = f"{self.name} found no path within {cfg.time_budget_s} s"
            return PlanFailure(PlanFailureReason.TIMEOUT, msg, _dt(deadline_s - cfg.time_budget_s), self.name)
        return found


def _after_checks(checks: int, deadline_s: float = math.inf) -> Any:
    """A termination condition that holds from its ``checks``-th evaluation on, or once ``deadline_s``
    (perf_counter) has passed: a budget of checks does the same work however busy the machine is, where a
    time budget does less under load and gives another path. Evaluated on the calling thread only."""
    count = 0

    def done() -> bool:
        nonlocal count
        count += 1
        return count > checks or time.perf_counter() > deadline_s

    return ob.PlannerTerminationCondition(done)


def _centre(costmap: Costmap, rc: tuple[int, int]) -> XY:
    x, y = costmap.spec.cell_to_world(rc[0], rc[1])
    return (float(x), float(y))


def _dt(t0: float) -> float:
    return time.perf_counter() - t0
