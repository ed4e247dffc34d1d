"""Which rooms a camera can see into: portal visibility over the floor plan, conservative by design.

A wall box standing from the floor to at least the lowest wall top (the *occluder height*) blocks
every ray of a camera below that height: a ray passing over a wall top is rising and can only meet
things taller than the walls beyond it. So, leaving out such tall things, a ray from the camera's
room reaches another room only across a stretch of room boundary that no such box covers: a
*portal* (a door gap, or a boundary left open). Following portals from the camera's room within
its horizontal field of view, narrowed at each portal, gives every room a ray can reach, and some
more (an L-shaped room counts as seen whole, a portal's span is taken a little wide).

``visible_rooms`` answers None, meaning "draw everything", whenever the argument does not hold:
a camera outside every room, in a wall, near or above the wall tops, or tilted far from level, and
a portal to the outside. The twin draws only what this leaves in (``twin.sim.occlusion``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from worlds.geometry2d import Corners, overlap_depth, point_in_polygon, rect_corners, rectilinear_rectangles
from worlds.model import Point, World, signed_area
from worlds.walls import wall_boxes

OUTSIDE = -1  # the neighbour index of a portal to outside the house
PROBE_M = 1e-3  # how far outside a room edge its coverage is tested
NEIGHBOUR_STEP_M = 0.05  # spacing of the points that find the room across a portal
PORTAL_PAD_M = 0.05  # a portal is taken this much longer at both ends
ANGLE_PAD_RAD = math.radians(1.0)  # and this much wider in angle
NEAR_PORTAL_M = 0.15  # a camera this close to a portal sees through it at any angle
CEILING_MARGIN_M = 0.05  # the camera must be this far below the occluder height
MAX_HALF_FOV_RAD = math.radians(80.0)  # wider views (a camera tilted far) are not culled
MAX_PORTAL_VISITS = 10_000  # a bound on the traversal; past it, draw everything


@dataclass(frozen=True)
class Portal:
    """An open stretch ``a``-``b`` of a room's boundary and the rooms across it (indices, or OUTSIDE)."""

    a: Point
    b: Point
    to: frozenset[int]


def _clip_to_convex(q0: np.ndarray, q1: np.ndarray, corners: Corners) -> tuple[float, float] | None:
    """The parameter interval of segment q0 + t (q1 - q0), t in [0, 1], inside a convex CCW polygon."""
    d = q1 - q0
    t0, t1 = 0.0, 1.0
    for e0, e1 in zip(corners, np.roll(corners, -1, axis=0), strict=True):
        normal = np.array([e1[1] - e0[1], e0[0] - e1[0]])  # outward for a CCW polygon
        num = float((q0 - e0) @ normal)
        den = float(d @ normal)
        if abs(den) < 1e-15:
            if num > 0.0:
                return None
            continue
        t = -num / den
        if den < 0.0:
            t0 = max(t0, t)
        else:
            t1 = min(t1, t)
        if t0 > t1:
            return None
    return t0, t1


def _uncovered(intervals: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """The parts of [0, 1] that no interval covers."""
    gaps = []
    cursor = 0.0
    for lo, hi in sorted(intervals):
        if lo > cursor + 1e-9:
            gaps.append((cursor, lo))
        cursor = max(cursor, hi)
    if cursor < 1.0 - 1e-9:
        gaps.append((cursor, 1.0))
    return gaps


def _distance_to_segment(x: float, y: float, a: Point, b: Point) -> float:
    ax, ay = a
    dx, dy = b[0] - ax, b[1] - ay
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0.0 else min(1.0, max(0.0, ((x - ax) * dx + (y - ay) * dy) / length2))
    return math.hypot(x - ax - t * dx, y - ay - t * dy)


def _point_in_convex(x: float, y: float, corners: Corners) -> bool:
    for e0, e1 in zip(corners, np.roll(corners, -1, axis=0), strict=True):
        if (e1[0] - e0[0]) * (y - e0[1]) - (e1[1] - e0[1]) * (x - e0[0]) < 0.0:
            return False
    return True


class RoomVisibility:
    """The portals of a world's rooms, and the rooms a camera pose can see into."""

    def __init__(self, world: World) -> None:
        self.world = world
        self.occluder_height_m = min((w.height_m for w in world.walls), default=0.0)
        solid = [
            box.corners()
            for wall in world.walls
            for box in wall_boxes(wall, [d for d in world.doors if d.wall_id == wall.wall_id])
            if box.z0_m <= 1e-9 and box.z1_m >= self.occluder_height_m - 1e-9
        ]
        self._room_rects = [
            [rect_corners((x0 + x1) / 2, (y0 + y1) / 2, x1 - x0, y1 - y0, 0.0) for x0, y0, x1, y1 in
             rectilinear_rectangles(room.polygon)]
            for room in world.rooms
        ]
        self.portals: tuple[tuple[Portal, ...], ...] = tuple(
            tuple(self._room_portals(i, solid)) for i in range(len(world.rooms))
        )
        # The solid boxes touching each room: a camera inside one is in a wall (see the room beyond).
        self._room_solid = [[c for c in solid if self._touches(i, c, 0.0)] for i in range(len(world.rooms))]

    # -- set-up -------------------------------------------------------------------------------
    def _room_portals(self, index: int, solid: list[Corners]) -> list[Portal]:
        polygon = self.world.rooms[index].polygon
        ccw = signed_area(polygon) > 0
        portals = []
        for p0, p1 in zip(polygon, polygon[1:] + polygon[:1], strict=True):
            a, b = np.asarray(p0, dtype=np.float64), np.asarray(p1, dtype=np.float64)
            length = float(np.hypot(*(b - a)))
            if length < 1e-9:
                continue
            u = (b - a) / length
            outward = np.array([u[1], -u[0]]) if ccw else np.array([-u[1], u[0]])
            q0, q1 = a + outward * PROBE_M, b + outward * PROBE_M
            covered = [span for c in solid if (span := _clip_to_convex(q0, q1, c)) is not None]
            for lo, hi in _uncovered(covered):
                steps = max(2, math.ceil((hi - lo) * length / NEIGHBOUR_STEP_M) + 1)
                across = {self._neighbour(index, q0 + t * (q1 - q0)) for t in np.linspace(lo, hi, steps)}
                start = a + u * (lo * length - PORTAL_PAD_M)
                end = a + u * (hi * length + PORTAL_PAD_M)
                portals.append(
                    Portal((float(start[0]), float(start[1])), (float(end[0]), float(end[1])), frozenset(across))
                )
        return portals

    def _neighbour(self, index: int, point: np.ndarray) -> int:
        x, y = float(point[0]), float(point[1])
        for j, room in enumerate(self.world.rooms):
            if j != index and point_in_polygon(x, y, room.polygon):
                return j
        return OUTSIDE

    def _touches(self, index: int, corners: Corners, pad_m: float) -> bool:
        lo, hi = corners.min(axis=0) - pad_m - 1e-9, corners.max(axis=0) + pad_m + 1e-9
        for rect in self._room_rects[index]:
            # The rectangle's own axes first, as a bounding-box test (a little wide), then all four.
            near = (rect.max(axis=0) > lo).all() and (rect.min(axis=0) < hi).all()
            if near and overlap_depth(rect, corners) > -pad_m:
                return True
        return False

    # -- queries ------------------------------------------------------------------------------
    def rooms_touching(self, corners: Corners, pad_m: float = 0.05) -> frozenset[int]:
        """The rooms within about ``pad_m`` of a footprint (from which it may be seen)."""
        return frozenset(i for i in range(len(self.world.rooms)) if self._touches(i, corners, pad_m))

    def room_at(self, x: float, y: float) -> int | None:
        for i, room in enumerate(self.world.rooms):
            if point_in_polygon(x, y, room.polygon):
                return i
        return None

    def visible_rooms(
        self, x: float, y: float, z: float, yaw_rad: float, half_fov_rad: float
    ) -> dict[int, list[tuple[float, float]]] | None:
        """The rooms a camera at (x, y, z) looking along ``yaw_rad`` with the horizontal half field of
        view ``half_fov_rad`` may see into, each with the angle intervals (relative to the view axis)
        through which it may be seen; None when that cannot be told (draw everything)."""
        if not 0.0 < z < self.occluder_height_m - CEILING_MARGIN_M or half_fov_rad > MAX_HALF_FOV_RAD:
            return None
        start = self.room_at(x, y)
        if start is None or any(_point_in_convex(x, y, c) for c in self._room_solid[start]):
            return None
        cos_yaw, sin_yaw = math.cos(yaw_rad), math.sin(yaw_rad)
        seen = {start: [(-half_fov_rad, half_fov_rad)]}
        stack = [(start, -half_fov_rad, half_fov_rad, frozenset((start,)))]
        visits = 0
        while stack:
            room, lo, hi, path = stack.pop()
            for portal in self.portals[room]:
                visits += 1
                if visits > MAX_PORTAL_VISITS:
                    return None
                span = self._span(portal, x, y, cos_yaw, sin_yaw, lo, hi)
                if span is None:
                    continue
                if OUTSIDE in portal.to:
                    return None
                for nxt in portal.to - path:
                    seen.setdefault(nxt, []).append(span)
                    stack.append((nxt, span[0], span[1], path | {nxt}))
        return seen

    @staticmethod
    def _span(
        portal: Portal, x: float, y: float, cos_yaw: float, sin_yaw: float, lo: float, hi: float
    ) -> tuple[float, float] | None:
        """The angles (relative to the view axis) at which the portal lies, within [lo, hi]; None if none."""
        if _distance_to_segment(x, y, portal.a, portal.b) < NEAR_PORTAL_M:
            return lo, hi
        ends = []
        for px, py in (portal.a, portal.b):
            dx, dy = px - x, py - y
            ends.append((dx * cos_yaw + dy * sin_yaw, -dx * sin_yaw + dy * cos_yaw))  # (forward, left)
        (f0, l0), (f1, l1) = ends
        eps = 1e-6
        if f0 < eps and f1 < eps:
            return None
        if f0 < eps or f1 < eps:  # clip the part behind the camera
            t = (eps - f0) / (f1 - f0)
            fc, lc = eps, l0 + t * (l1 - l0)
            (f0, l0), (f1, l1) = ((fc, lc), (f1, l1)) if f0 < eps else ((f0, l0), (fc, lc))
        a0, a1 = math.atan2(l0, f0), math.atan2(l1, f1)
        a, b = max(lo, min(a0, a1) - ANGLE_PAD_RAD), min(hi, max(a0, a1) + ANGLE_PAD_RAD)
        return (a, b) if a <= b else None


def view_cone(R_world_optical: np.ndarray, hfov_rad: float, vfov_rad: float) -> tuple[float, float] | None:
    """(yaw of the view axis, horizontal half-angle covering the frustum) of an optical frame
    (z forward, x right, y down), or None for a view too steep to tell."""
    axis = R_world_optical[:, 2]
    if math.hypot(axis[0], axis[1]) < 0.5:  # pitched beyond 60 deg: the frustum may near the vertical
        return None
    yaw = math.atan2(axis[1], axis[0])
    tx, ty = math.tan(hfov_rad / 2), math.tan(vfov_rad / 2)
    half = 0.0
    for sx, sy in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
        ray = R_world_optical @ np.array([sx * tx, sy * ty, 1.0])
        if math.hypot(ray[0], ray[1]) < 1e-6:
            return None
        rel = math.atan2(ray[1], ray[0]) - yaw
        half = max(half, abs(math.atan2(math.sin(rel), math.cos(rel))))
    return yaw, half + ANGLE_PAD_RAD
