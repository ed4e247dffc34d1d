"""A minimal spawner of a ``World`` as boxes (walls with door gaps, objects as their bounding boxes).

The episode runner uses it when the full world builder is not available: it is enough for the GT
semantic camera (one body per object instance) and for collisions, not for realistic rendering.
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass

from twin.scenery import WALL_RGBA, add_box, add_floor
from twin.sim import Simulation
from worlds.model import Door, Wall, World


@dataclass(frozen=True)
class SpawnedWorld:
    floor_id: int
    wall_ids: tuple[int, ...]
    body_to_object: dict[int, tuple[int, str]]  # body id -> (instance index in world.objects, category)


def category_rgba(category: str) -> tuple[float, float, float, float]:
    """A stable colour per category (a hash of the name, not Python's salted ``hash``)."""
    h = zlib.crc32(category.encode())
    return (0.25 + 0.6 * ((h & 0xFF) / 255), 0.25 + 0.6 * (((h >> 8) & 0xFF) / 255),
            0.25 + 0.6 * (((h >> 16) & 0xFF) / 255), 1.0)  # fmt: skip


def wall_pieces(wall: Wall, doors: tuple[Door, ...]) -> list[tuple[float, float]]:
    """Intervals [s0, s1] along the wall (from its start, extended by half the thickness) left solid."""
    length = wall.length_m
    half_t = wall.thickness_m / 2.0
    (x0, y0), (x1, y1) = wall.start, wall.end
    ux, uy = (x1 - x0) / length, (y1 - y0) / length
    gaps = sorted(
        (s - d.width_m / 2.0, s + d.width_m / 2.0)
        for d in doors
        if d.wall_id == wall.wall_id
        for s in [(d.center_x_m - x0) * ux + (d.center_y_m - y0) * uy]
    )
    pieces, cursor = [], -half_t
    for g0, g1 in gaps:
        if g0 > cursor + 1e-6:
            pieces.append((cursor, g0))
        cursor = max(cursor, g1)
    if length + half_t > cursor + 1e-6:
        pieces.append((cursor, length + half_t))
    return pieces


def spawn_world_boxes(sim: Simulation, world: World) -> SpawnedWorld:
    floor = add_floor(sim)
    walls: list[int] = []
    for wall in world.walls:
        (x0, y0), (x1, y1) = wall.start, wall.end
        yaw = math.atan2(y1 - y0, x1 - x0)
        ux, uy = math.cos(yaw), math.sin(yaw)
        for s0, s1 in wall_pieces(wall, world.doors):
            mid = (s0 + s1) / 2.0
            centre = (x0 + ux * mid, y0 + uy * mid, wall.height_m / 2.0)
            half = ((s1 - s0) / 2.0, wall.thickness_m / 2.0, wall.height_m / 2.0)
            walls.append(add_box(sim, centre, half, WALL_RGBA, yaw))
    bodies: dict[int, tuple[int, str]] = {}
    for index, obj in enumerate(world.objects):
        w, d, h = (max(s, 0.02) for s in obj.size_m)
        centre = (obj.pose.x_m, obj.pose.y_m, obj.pose.z_m + h / 2.0)
        body = add_box(sim, centre, (w / 2.0, d / 2.0, h / 2.0), category_rgba(obj.category), obj.pose.yaw_rad)
        bodies[body] = (index, obj.category)
    return SpawnedWorld(floor, tuple(walls), bodies)
