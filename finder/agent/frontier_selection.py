"""Frontier selection (paper IV-D 1): an injected scorer, hysteresis and a blacklist of failed frontiers.

A :class:`FrontierScorer` turns one frontier into a number (higher is better). Finder's scorer is
the frontier's unified-map value; the nearest-frontier baseline scores by negative distance, so
baselines are configurations of the same selector. The :class:`FrontierSelector` keeps the current
frontier for at least ``min_commit_selections`` selections and afterwards unless another one beats
it by ``hysteresis_margin`` (in the scorer's units). It skips a frontier whose midpoint lies within
``blacklist_radius_m`` of a blacklisted (failed) point, but a ban is not forever: it lasts
``blacklist_selections`` selections (doubling with each further failure at the same place), and
:meth:`FrontierSelector.release` lifts the bans early when nothing else is left, so every frontier is
tried in score order, and retried, before exploration gives up; a point that failed
``max_strikes`` times stays banned.

With ``keep_rule="last_value"`` (VLFM's, ``vlfm/policy/itm_policy.py``) the current frontier (the
one nearest the last point within ``match_radius_m``) is kept while its score plus
``hysteresis_margin`` exceeds the score it had when last chosen or kept, however much better
another one is; else the best is taken.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal, Protocol, runtime_checkable

from finder.errors import ConfigError
from finder.mapping.frontiers import Frontier
from finder.types import Pose2D

XY = tuple[float, float]


@runtime_checkable
class FrontierScorer(Protocol):
    """Value of exploring ``frontier`` from ``robot`` (higher is better)."""

    @property
    def name(self) -> str: ...

    def score(self, frontier: Frontier, robot: Pose2D) -> float: ...


@runtime_checkable
class SetFrontierScorer(FrontierScorer, Protocol):
    """A scorer whose values depend on the other frontiers too (L3MVN ranks at most four candidates)."""

    def score_all(self, frontiers: Sequence[Frontier], robot: Pose2D) -> list[float]: ...


@dataclass(frozen=True)
class UnifiedValueScorer:
    """Finder: the frontier's unified score (Eq. 6), minus a small distance cost that breaks ties."""

    distance_weight_per_m: float = 1e-3

    @property
    def name(self) -> str:
        return "unified"

    def score(self, frontier: Frontier, robot: Pose2D) -> float:
        distance = math.hypot(frontier.x_m - robot.x_m, frontier.y_m - robot.y_m)
        return float(frontier.value) - self.distance_weight_per_m * distance


@dataclass(frozen=True)
class NearestFrontierScorer:
    """Baseline: the nearest frontier (Euclidean from the robot) wins."""

    @property
    def name(self) -> str:
        return "nearest"

    def score(self, frontier: Frontier, robot: Pose2D) -> float:
        return -math.hypot(frontier.x_m - robot.x_m, frontier.y_m - robot.y_m)


@dataclass(frozen=True)
class FrontierSelectorConfig:
    hysteresis_margin: float = 0.05  # a challenger must beat the current frontier by this much
    match_radius_m: float = 1.0  # a frontier this close to the current goal is "the same" (midpoints drift)
    blacklist_radius_m: float = 0.5
    min_distance_m: float = 0.0  # frontiers nearer than this (e.g. under the robot) are skipped
    min_commit_selections: int = 5  # keep a new frontier this many selections (2 s at 2.5 Hz) if it persists
    blacklist_selections: int = 40  # a failed point is skipped this many selections (16 s), doubled per strike
    max_strikes: int = 3  # failures at one point after which it is never retried
    keep_rule: Literal["margin", "last_value"] = "margin"  # against the best, or against its own last score

    def __post_init__(self) -> None:
        if self.keep_rule not in ("margin", "last_value"):
            raise ConfigError(f"FrontierSelectorConfig.keep_rule must be margin or last_value, got {self.keep_rule!r}")
        if self.hysteresis_margin < 0.0:
            raise ConfigError("FrontierSelectorConfig.hysteresis_margin must be >= 0")
        if self.min_commit_selections < 0 or self.blacklist_selections < 1 or self.max_strikes < 1:
            raise ConfigError(
                "FrontierSelectorConfig needs min_commit_selections >= 0, blacklist_selections >= 1, max_strikes >= 1"
            )
        for name in ("match_radius_m", "blacklist_radius_m", "min_distance_m"):
            if getattr(self, name) < 0.0:
                raise ConfigError(f"FrontierSelectorConfig.{name} must be >= 0")


@dataclass(frozen=True)
class FrontierChoice:
    frontier: Frontier
    score: float
    kept: bool  # True when hysteresis kept the previous frontier


@dataclass(frozen=True)
class _Ban:
    xy: XY
    until: int  # selection count at which the ban expires
    strikes: int  # failures recorded at this point


class FrontierSelector:
    """Chooses the frontier to explore; remembers the current one and the (expiring) blacklist."""

    def __init__(self, scorer: FrontierScorer, config: FrontierSelectorConfig | None = None) -> None:
        self.scorer = scorer
        self.config = config or FrontierSelectorConfig()
        self._current: XY | None = None
        self._bans: list[_Ban] = []
        self._clock = 0  # selections made so far
        self._commit_left = 0
        self._last_score = -math.inf  # the current frontier's score when last chosen or kept

    @property
    def current(self) -> XY | None:
        return self._current

    @property
    def blacklist(self) -> tuple[XY, ...]:
        """The points banned now."""
        return tuple(b.xy for b in self._bans if self._active(b))

    def reset_current(self) -> None:
        self._current = None
        self._commit_left = 0

    def blacklist_point(self, xy: XY) -> None:
        """Skip frontiers near ``xy`` for a while (it failed to plan, or was reached in vain); a repeat
        failure at the same place doubles the ban, ``max_strikes`` failures make it permanent."""
        c = self.config
        p = (float(xy[0]), float(xy[1]))
        old = [b for b in self._bans if _near(b.xy, p, c.blacklist_radius_m)]
        strikes = 1 + max((b.strikes for b in old), default=0)
        self._bans = [b for b in self._bans if b not in old]
        self._bans.append(_Ban(p, self._clock + c.blacklist_selections * 2 ** (strikes - 1), strikes))
        if self._current is not None and _near(self._current, p, c.blacklist_radius_m):
            self.reset_current()

    def release(self) -> bool:
        """Lift every ban that is not permanent (nothing else is left to try); True if any was lifted."""
        lifted = False
        for i, b in enumerate(self._bans):
            if self._active(b) and b.strikes < self.config.max_strikes:
                self._bans[i] = _Ban(b.xy, self._clock, b.strikes)
                lifted = True
        return lifted

    def is_blacklisted(self, frontier: Frontier) -> bool:
        return any(
            self._active(b) and _near((frontier.x_m, frontier.y_m), b.xy, self.config.blacklist_radius_m)
            for b in self._bans
        )

    def _active(self, ban: _Ban) -> bool:
        return ban.strikes >= self.config.max_strikes or self._clock < ban.until

    def admissible(self, frontiers: Sequence[Frontier], robot: Pose2D) -> list[Frontier]:
        """The frontiers not banned and not nearer than ``min_distance_m``, unscored, in input order."""
        return [f for f in frontiers
                if not self.is_blacklisted(f) and _dist((f.x_m, f.y_m), robot) >= self.config.min_distance_m]

    def candidates(self, frontiers: Sequence[Frontier], robot: Pose2D) -> list[tuple[float, Frontier]]:
        """(score, frontier) of the admissible frontiers, best first (ties: nearer, then x, y)."""
        admissible = self.admissible(frontiers, robot)
        if isinstance(self.scorer, SetFrontierScorer):
            scores = self.scorer.score_all(admissible, robot)
        else:
            scores = [self.scorer.score(f, robot) for f in admissible]
        out = list(zip(scores, admissible, strict=True))
        out.sort(key=lambda sf: (-sf[0], _dist((sf[1].x_m, sf[1].y_m), robot), sf[1].x_m, sf[1].y_m))
        return out

    def select(self, frontiers: Sequence[Frontier], robot: Pose2D) -> FrontierChoice | None:
        """The frontier to head for now, or ``None`` when no admissible frontier remains."""
        self._clock += 1
        ranked = self.candidates(frontiers, robot)
        if not ranked:
            self.reset_current()
            return None
        best_score, best = ranked[0]
        if self._current is not None:
            same = [(s, f) for s, f in ranked if _near((f.x_m, f.y_m), self._current, self.config.match_radius_m)]
            if same:
                cur_score, cur = min(same, key=lambda sf: _dist((sf[1].x_m, sf[1].y_m), self._current_pose()))
                committed = self._commit_left > 0
                self._commit_left = max(self._commit_left - 1, 0)
                if committed or self._keeps(cur_score, best_score):
                    self._current, self._last_score = (cur.x_m, cur.y_m), cur_score
                    return FrontierChoice(cur, cur_score, kept=True)
        self._current, self._last_score = (best.x_m, best.y_m), best_score
        self._commit_left = self.config.min_commit_selections
        return FrontierChoice(best, best_score, kept=False)

    def _keeps(self, cur_score: float, best_score: float) -> bool:
        if self.config.keep_rule == "last_value":
            return cur_score + self.config.hysteresis_margin > self._last_score
        return best_score <= cur_score + self.config.hysteresis_margin

    def _current_pose(self) -> Pose2D:
        assert self._current is not None
        return Pose2D(self._current[0], self._current[1], 0.0)


def _dist(a: XY, robot: Pose2D | XY) -> float:
    bx, by = (robot.x_m, robot.y_m) if isinstance(robot, Pose2D) else robot
    return math.hypot(a[0] - bx, a[1] - by)


def _near(a: XY, b: XY, radius_m: float) -> bool:
    return math.hypot(a[0] - b[0], a[1] - b[1]) <= radius_m
