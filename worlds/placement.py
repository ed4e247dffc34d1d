"""Candidate poses and collision rules for placing objects in a room (pure geometry)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from worlds.geometry2d import Corners, corners_in_polygon, overlap_depth, rect_corners, wall_corners
from worlds.model import ObjectPose, PlacedObject, Room, Wall, World
from worlds.occupancy import object_footprint

Size = tuple[float, float, float]


@dataclass(frozen=True)
class Edge:
    """A room edge from ``p0`` to ``p1`` with unit direction ``d`` and inward normal ``n``."""

    p0: tuple[float, float]
    p1: tuple[float, float]
    d: tuple[float, float]
    n: tuple[float, float]
    length_m: float


def room_edges(room: Room) -> list[Edge]:
    pts = room.polygon
    ccw = sum(a[0] * b[1] - b[0] * a[1] for a, b in zip(pts, pts[1:] + pts[:1], strict=True)) > 0
    out = []
    for a, b in zip(pts, pts[1:] + pts[:1], strict=True):
        length = math.dist(a, b)
        d = ((b[0] - a[0]) / length, (b[1] - a[1]) / length)
        n = (-d[1], d[0]) if ccw else (d[1], -d[0])
        out.append(Edge(a, b, d, n, length))
    return out


def yaw_facing(n: tuple[float, float]) -> float:
    """The yaw whose front (local -y) points along ``n``."""
    return math.atan2(n[0], -n[1])


def front_dir(yaw_rad: float) -> tuple[float, float]:
    return (math.sin(yaw_rad), -math.cos(yaw_rad))


def side_dir(yaw_rad: float) -> tuple[float, float]:
    return (math.cos(yaw_rad), math.sin(yaw_rad))


def against_edge(edge: Edge, along_m: float, size: Size, inset_m: float) -> ObjectPose:
    """Back against ``edge`` at ``along_m`` from its start, facing into the room."""
    off = inset_m + size[1] / 2
    x = edge.p0[0] + edge.d[0] * along_m + edge.n[0] * off
    y = edge.p0[1] + edge.d[1] * along_m + edge.n[1] * off
    return ObjectPose(x, y, yaw_facing(edge.n))


def wall_pose(room: Room, size: Size, inset_m: float, rng: np.random.Generator) -> ObjectPose | None:
    edges = [e for e in room_edges(room) if e.length_m > size[0] + 2 * inset_m]
    if not edges:
        return None
    lengths = np.array([e.length_m for e in edges])
    edge = edges[int(rng.choice(len(edges), p=lengths / lengths.sum()))]
    half = inset_m + size[0] / 2
    return against_edge(edge, float(rng.uniform(half, edge.length_m - half)), size, inset_m)


def corner_pose(room: Room, size: Size, inset_m: float, rng: np.random.Generator) -> ObjectPose | None:
    edges = room_edges(room)
    k = len(edges)
    convex = []
    for i in range(k):  # corner at the end of edge i / start of edge i+1
        e_in, e_out = edges[i], edges[(i + 1) % k]
        cross = e_in.d[0] * e_out.d[1] - e_in.d[1] * e_out.d[0]
        if (cross > 0) == _ccw(room):
            convex.append((e_in, e_out))
    if not convex:
        return None
    e_in, e_out = convex[int(rng.integers(len(convex)))]
    half = inset_m + size[0] / 2
    if rng.random() < 0.5 and e_out.length_m > 2 * half:
        return against_edge(e_out, half, size, inset_m)
    if e_in.length_m > 2 * half:
        return against_edge(e_in, e_in.length_m - half, size, inset_m)
    return None


def _ccw(room: Room) -> bool:
    pts = room.polygon
    return sum(a[0] * b[1] - b[0] * a[1] for a, b in zip(pts, pts[1:] + pts[:1], strict=True)) > 0


def middle_pose(room: Room, size: Size, clearance_m: float, rng: np.random.Generator) -> ObjectPose | None:
    x0, y0, x1, y1 = room.bounds
    yaw = float(rng.integers(4)) * math.pi / 2
    reach = math.hypot(size[0], size[1]) / 2 + clearance_m
    if x1 - x0 < 2 * reach and y1 - y0 < 2 * reach:
        return None
    x = float(rng.uniform(x0 + min(reach, (x1 - x0) / 2), x1 - min(reach, (x1 - x0) / 2)))
    y = float(rng.uniform(y0 + min(reach, (y1 - y0) / 2), y1 - min(reach, (y1 - y0) / 2)))
    return ObjectPose(x, y, yaw)


def offset_pose(ref: ObjectPose, forward_m: float, lateral_m: float, yaw_rad: float, z_m: float = 0.0) -> ObjectPose:
    f, s = front_dir(ref.yaw_rad), side_dir(ref.yaw_rad)
    return ObjectPose(ref.x_m + f[0] * forward_m + s[0] * lateral_m,
                      ref.y_m + f[1] * forward_m + s[1] * lateral_m, yaw_rad, z_m)


@dataclass
class Obstacles:
    """What a new floor object must avoid: walls, door clearance zones, placed objects."""

    walls: list[Corners]
    door_zones: list[Corners]

    @classmethod
    def of(cls, world: World, door_clearance_m: float) -> Obstacles:
        by_id: dict[str, Wall] = {w.wall_id: w for w in world.walls}
        zones = []
        for door in world.doors:
            wall = by_id[door.wall_id]
            (x0, y0), (x1, y1) = wall.start, wall.end
            yaw = math.atan2(y1 - y0, x1 - x0)
            zones.append(rect_corners(door.center_x_m, door.center_y_m, door.width_m + 0.3,
                                      wall.thickness_m + 2 * door_clearance_m, yaw))
        return cls([wall_corners(w) for w in world.walls], zones)


def collides(obj: PlacedObject, others: list[PlacedObject], ignore: str | None = None) -> bool:
    """3D box overlap of ``obj`` with any of ``others`` (footprints and height intervals)."""
    fp = object_footprint(obj)
    reach = math.hypot(obj.size_m[0], obj.size_m[1]) / 2
    for other in others:
        if other.instance_id == ignore:
            continue
        if math.hypot(obj.pose.x_m - other.pose.x_m, obj.pose.y_m - other.pose.y_m) > (
                reach + math.hypot(other.size_m[0], other.size_m[1]) / 2):
            continue
        z_overlap = min(obj.top_z_m, other.top_z_m) - max(obj.pose.z_m, other.pose.z_m)
        if z_overlap > 1e-4 and overlap_depth(fp, object_footprint(other)) > 1e-4:
            return True
    return False


def floor_ok(obj: PlacedObject, room: Room, obstacles: Obstacles, others: list[PlacedObject]) -> bool:
    fp = object_footprint(obj)
    if not corners_in_polygon(fp, room.polygon):
        return False
    lo, hi = fp.min(axis=0), fp.max(axis=0)
    for shape in (*obstacles.walls, *obstacles.door_zones):
        if (shape.min(axis=0) < hi).all() and (shape.max(axis=0) > lo).all() and overlap_depth(fp, shape) > 1e-6:
            return False
    return not collides(obj, others)
