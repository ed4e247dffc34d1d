"""What the agent knows of its targets between decisions, and the found rule of paper IV-D.

:class:`TargetEvidence` turns each frame's detections into that knowledge: waypoints located by depth
feed the :class:`~finder.perception.tracking.TargetTracker` (those nearer than
``min_waypoint_range_m``, or near a waypoint given up earlier, do not, as in VLFM); detections
without a depth fix become far sightings (:mod:`finder.agent.sightings`) when the agent follows
them; and a target seen within ``found_distance_m`` counts towards ``near_confirmations``. The
planner (:class:`finder.agent.search.FinderAgent`) asks it which targets are found and which tracks
may still be followed; it sees only frames and detections, never simulator truth.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

from finder.agent.sightings import SightingMemory, far_sighting
from finder.agent.state import XY, AgentConfig
from finder.geometry import FloatArray
from finder.mapping.grid import OccupancyGrid
from finder.perception.tracking import TargetTracker, TrackedTarget
from finder.perception.waypoints import TargetWaypoint, closest_point_waypoint, nearer_than_depth
from finder.types import Detection, Pose2D, RgbdFrame


def distance_m(p: Sequence[float] | FloatArray, robot: Pose2D) -> float:
    """How far the point ``p`` (x, y in the world) lies from the robot."""
    return math.hypot(float(p[0]) - robot.x_m, float(p[1]) - robot.y_m)


class TargetEvidence:
    """The waypoint tracks, far sightings, close sightings and given-up waypoints of the targets."""

    def __init__(self, config: AgentConfig, tracker: TargetTracker) -> None:
        self.config = config
        self.tracker = tracker
        self.sightings = SightingMemory(config.sightings)
        self._rejected: list[tuple[str, XY]] = []
        self._near_hits: dict[str, int] = {}

    def observe(
        self,
        frame: RgbdFrame,
        detections: Sequence[Detection],
        active: Sequence[str],
        pose: Pose2D,
        grid: Callable[[], OccupancyGrid],
    ) -> None:
        """One frame's detections of the ``active`` targets (``grid``: the occupancy grid, asked for only when
        a far sighting needs it)."""
        waypoints: list[TargetWaypoint] = []
        unlocated = []
        close: set[str] = set()
        for det in detections:
            if det.label not in active or det.score < self.config.min_target_score:
                continue
            wp = closest_point_waypoint(frame, det, self.config.waypoint)
            if wp is not None:
                waypoints.append(wp)
            point = wp.point_world if wp is not None else nearer_than_depth(frame, det, self.config.waypoint)
            if point is None:
                if self.config.sightings.follow:
                    unlocated.append(det)  # beyond the depth range, or too little depth
            elif distance_m(point, pose) <= self.config.found_distance_m:
                close.add(det.label)
        if unlocated:
            located = {w.label for w in waypoints}
            occupancy = grid()
            for det in unlocated:
                sighting = None if det.label in located else far_sighting(frame, det, occupancy, self.config.sightings)
                if sighting is not None:
                    self.sightings.observe(sighting)
        min_range = self.config.min_waypoint_range_m
        far = [w for w in waypoints if w.range_m >= min_range and not self.rejected_near(w.label, w.point_world)]
        self.tracker.update(far)
        self._count_close(close)

    def _count_close(self, close_now: set[str]) -> None:
        """Consecutive decisions each target was seen within ``found_distance_m`` (a gap restarts the count)."""
        for label in list(self._near_hits):
            if label not in close_now:
                self._near_hits.pop(label)
        for label in close_now:
            self._near_hits[label] = self._near_hits.get(label, 0) + 1

    def is_found(self, label: str, pose: Pose2D) -> bool:
        """Its confirmed track is within ``found_distance_m``, or it was seen within it in
        ``near_confirmations`` consecutive decisions."""
        track = self.tracker.nearest(label, pose.x_m, pose.y_m, confirmed_only=True)
        by_track = track is not None and distance_m(track.goal_world, pose) <= self.config.found_distance_m
        return by_track or self._near_hits.get(label, 0) >= self.config.near_confirmations

    def forget(self, label: str) -> None:
        """A found target: its tracks, sightings and close count go."""
        self.tracker.forget(label)
        self.sightings.forget(label)
        self._near_hits.pop(label, None)

    def followable_tracks(self, labels: Sequence[str]) -> list[TrackedTarget]:
        """The tracks of ``labels`` not near a waypoint given up earlier."""
        tracks = [t for label in labels for t in self.tracker.tracks(label)]
        return [t for t in tracks if not self.rejected_near(t.label, t.goal_world)]

    def reject_waypoint(self, label: str, xy_m: XY) -> None:
        """A waypoint reached yet not within epsilon, or unreachable: not followed again."""
        self._rejected.append((label, xy_m))

    def rejected_near(self, label: str, point: Sequence[float] | FloatArray) -> bool:
        """Whether ``point`` lies within the reject radius of a waypoint of ``label`` given up earlier."""
        radius = self.config.target_reject_radius_m
        x, y = float(point[0]), float(point[1])
        return any(lab == label and math.hypot(rx - x, ry - y) <= radius for lab, (rx, ry) in self._rejected)
