"""Target instances tracked over frames, so the navigation controller gets a stable goal.

A waypoint of a label joins the nearest track of that label whose goal lies within
``merge_distance_m`` on the ground plane (one waypoint per track per update, greedy by distance);
otherwise it starts a new track. A track's goal is an exponential moving average of its
waypoints; a track becomes ``confirmed`` after ``min_observations`` waypoints.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from finder.errors import ConfigError
from finder.geometry import FloatArray
from finder.perception.waypoints import TargetWaypoint


@dataclass(frozen=True)
class TrackerConfig:
    merge_distance_m: float = 1.0
    smoothing: float = 0.3  # weight of a new waypoint in the goal average
    min_observations: int = 2

    def __post_init__(self) -> None:
        if self.merge_distance_m <= 0.0:
            raise ConfigError("TrackerConfig.merge_distance_m must be > 0")
        if not 0.0 < self.smoothing <= 1.0:
            raise ConfigError("TrackerConfig.smoothing must be in (0, 1]")
        if self.min_observations < 1:
            raise ConfigError("TrackerConfig.min_observations must be >= 1")


@dataclass(frozen=True)
class TrackedTarget:
    track_id: int
    label: str
    goal_world: FloatArray  # (3,) smoothed closest point
    best_score: float
    n_observations: int
    first_seen_s: float
    last_seen_s: float
    confirmed: bool


def _xy_distance(a: FloatArray, b: FloatArray) -> float:
    return math.hypot(float(a[0] - b[0]), float(a[1] - b[1]))


class TargetTracker:
    """Merges per-frame target waypoints into instances with smoothed goals (ids start at 0)."""

    def __init__(self, config: TrackerConfig | None = None) -> None:
        self.config = config or TrackerConfig()
        self._tracks: list[TrackedTarget] = []
        self._next_id = 0

    def update(self, waypoints: Sequence[TargetWaypoint]) -> list[TrackedTarget]:
        """Fold one frame's waypoints in; returns the tracks they updated or created."""
        touched: set[int] = set()
        pairs = sorted(
            (_xy_distance(w.point_world, t.goal_world), wi, ti)
            for wi, w in enumerate(waypoints)
            for ti, t in enumerate(self._tracks)
            if t.label == w.label and _xy_distance(w.point_world, t.goal_world) <= self.config.merge_distance_m
        )
        used_w: set[int] = set()
        for _, wi, ti in pairs:
            if wi in used_w or ti in touched:
                continue
            used_w.add(wi)
            touched.add(ti)
            self._tracks[ti] = self._merge(self._tracks[ti], waypoints[wi])
        for wi, w in enumerate(waypoints):
            if wi not in used_w:
                touched.add(len(self._tracks))
                self._tracks.append(self._new(w))
        return [self._tracks[i] for i in sorted(touched)]

    def _new(self, w: TargetWaypoint) -> TrackedTarget:
        goal = np.asarray(w.point_world, dtype=np.float64).copy()
        confirmed = self.config.min_observations <= 1
        self._next_id += 1
        return TrackedTarget(self._next_id - 1, w.label, goal, w.score, 1, w.stamp_s, w.stamp_s, confirmed)

    def _merge(self, t: TrackedTarget, w: TargetWaypoint) -> TrackedTarget:
        a = self.config.smoothing
        goal = (1.0 - a) * t.goal_world + a * np.asarray(w.point_world, dtype=np.float64)
        n = t.n_observations + 1
        return replace(
            t,
            goal_world=goal,
            best_score=max(t.best_score, w.score),
            n_observations=n,
            last_seen_s=max(t.last_seen_s, w.stamp_s),
            confirmed=n >= self.config.min_observations,
        )

    def tracks(self, label: str | None = None, confirmed_only: bool = False) -> list[TrackedTarget]:
        return [t for t in self._tracks if (label is None or t.label == label) and (t.confirmed or not confirmed_only)]

    def nearest(self, label: str, x_m: float, y_m: float, confirmed_only: bool = True) -> TrackedTarget | None:
        """The track of ``label`` whose goal is nearest to (x, y), or ``None``."""
        here = np.array([x_m, y_m, 0.0])
        candidates = self.tracks(label, confirmed_only)
        return min(candidates, key=lambda t: (_xy_distance(t.goal_world, here), t.track_id), default=None)

    def forget(self, label: str) -> None:
        """Drop every track of a label (e.g. once that target has been found)."""
        self._tracks = [t for t in self._tracks if t.label != label]
