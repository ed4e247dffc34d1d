"""Walls and doors from a tiling of rectilinear room polygons."""

from __future__ import annotations

import itertools
import math
from collections import defaultdict
from dataclasses import dataclass

from worlds.geometry2d import Corners, rect_corners
from worlds.model import WALL_HEIGHT_M, Door, Room, Wall, signed_area

_EPS = 1e-6


@dataclass(frozen=True)
class WallConfig:
    exterior_thickness_m: float = 0.2
    interior_thickness_m: float = 0.1
    height_m: float = WALL_HEIGHT_M


def _key(v: float) -> float:
    return round(v, 6)


def _room_edges(room: Room) -> list[tuple[str, float, float, float, int]]:
    """Edges as (axis, line coordinate, lo, hi, side) with side = +1 if the room lies on the + side."""
    out = []
    pts = room.polygon
    ccw = signed_area(pts) > 0
    for (x0, y0), (x1, y1) in zip(pts, pts[1:] + pts[:1], strict=True):
        if abs(x0 - x1) < _EPS:  # vertical edge: interior on the left of travel (for ccw)
            up = y1 > y0
            side = -1 if up == ccw else 1
            out.append(("v", _key(x0), min(y0, y1), max(y0, y1), side))
        elif abs(y0 - y1) < _EPS:
            right = x1 > x0
            side = 1 if right == ccw else -1
            out.append(("h", _key(y0), min(x0, x1), max(x0, x1), side))
        else:
            raise ValueError(f"room {room.room_id} polygon is not axis-aligned")
    return out


def build_walls(rooms: tuple[Room, ...], config: WallConfig | None = None) -> tuple[Wall, ...]:
    """One wall per maximal boundary stretch with the same rooms on both sides.

    Interior walls are centred on the shared edge; exterior walls are pushed outwards so that
    their inner face lies on the house outline.
    """
    cfg = config or WallConfig()
    lines: dict[tuple[str, float], list[tuple[float, float, str, int]]] = defaultdict(list)
    for room in rooms:
        for axis, coord, lo, hi, side in _room_edges(room):
            lines[(axis, coord)].append((lo, hi, room.room_id, side))
    walls: list[Wall] = []
    for (axis, coord), spans in sorted(lines.items()):
        for lo, hi, minus, plus in _merged_pieces(spans):
            walls.append(_make_wall(len(walls), axis, coord, lo, hi, minus, plus, cfg))
    return tuple(walls)


def _merged_pieces(
    spans: list[tuple[float, float, str, int]],
) -> list[tuple[float, float, str | None, str | None]]:
    cuts = sorted({_key(v) for lo, hi, _, _ in spans for v in (lo, hi)})
    pieces: list[tuple[float, float, str | None, str | None]] = []
    for lo, hi in itertools.pairwise(cuts):
        mid = (lo + hi) / 2
        minus = next((r for a, b, r, s in spans if s < 0 and a < mid < b), None)
        plus = next((r for a, b, r, s in spans if s > 0 and a < mid < b), None)
        if minus is None and plus is None:
            continue
        if pieces and pieces[-1][2:] == (minus, plus) and abs(pieces[-1][1] - lo) < _EPS:
            pieces[-1] = (pieces[-1][0], hi, minus, plus)
        else:
            pieces.append((lo, hi, minus, plus))
    return pieces


def _make_wall(
    index: int, axis: str, coord: float, lo: float, hi: float, minus: str | None, plus: str | None,
    cfg: WallConfig,
) -> Wall:
    exterior = minus is None or plus is None
    thickness = cfg.exterior_thickness_m if exterior else cfg.interior_thickness_m
    offset = 0.0
    if exterior:  # push outwards, away from the room
        offset = thickness / 2 if plus is None else -thickness / 2
    c = coord + offset
    start, end = ((c, lo), (c, hi)) if axis == "v" else ((lo, c), (hi, c))
    rooms = tuple(r for r in (minus, plus) if r is not None)
    return Wall(f"wall_{index}", start, end, thickness, cfg.height_m, exterior, rooms)


def door_in_wall(wall: Wall, door_id: str, along_m: float, width_m: float, rooms: tuple[str, str]) -> Door:
    """A door centred ``along_m`` metres from the wall's start point."""
    (x0, y0), (x1, y1) = wall.start, wall.end
    t = along_m / wall.length_m
    return Door(door_id, wall.wall_id, x0 + t * (x1 - x0), y0 + t * (y1 - y0), width_m, rooms)


def shared_walls(walls: tuple[Wall, ...]) -> dict[frozenset[str], list[Wall]]:
    """Interior walls grouped by the pair of rooms they separate."""
    out: dict[frozenset[str], list[Wall]] = defaultdict(list)
    for w in walls:
        if not w.exterior and len(w.rooms) == 2:
            out[frozenset(w.rooms)].append(w)
    return out


def wall_pieces(wall: Wall, doors: list[Door]) -> list[tuple[float, float, float, float]]:
    """Boxes of a wall as (start along, end along, z bottom, z top): solid runs plus door lintels."""
    x0, y0 = wall.start
    length = wall.length_m
    ext = wall.thickness_m / 2
    cuts = []
    for door in doors:
        along = math.hypot(door.center_x_m - x0, door.center_y_m - y0)
        cuts.append((along - door.width_m / 2, along + door.width_m / 2, door.height_m))
    cuts.sort()
    pieces = []
    cursor = -ext
    for lo, hi, top in cuts:
        if lo > cursor:
            pieces.append((cursor, lo, 0.0, wall.height_m))
        if top < wall.height_m:
            pieces.append((lo, hi, top, wall.height_m))
        cursor = max(cursor, hi)
    if length + ext > cursor:
        pieces.append((cursor, length + ext, 0.0, wall.height_m))
    return pieces


@dataclass(frozen=True)
class WallBox:
    """One box of a wall as built: centre (m), length along the wall, thickness, bottom and top z."""

    center_x_m: float
    center_y_m: float
    yaw_rad: float
    length_m: float
    thickness_m: float
    z0_m: float
    z1_m: float

    @property
    def is_lintel(self) -> bool:
        return self.z0_m > 0.0

    def corners(self) -> Corners:
        return rect_corners(self.center_x_m, self.center_y_m, self.length_m, self.thickness_m, self.yaw_rad)


def wall_boxes(wall: Wall, doors: list[Door]) -> list[WallBox]:
    """The boxes of ``wall_pieces`` placed in the world."""
    (x0, y0), yaw = wall.start, wall.yaw_rad
    ux, uy = math.cos(yaw), math.sin(yaw)
    boxes = []
    for a, b, z0, z1 in wall_pieces(wall, doors):
        mid = (a + b) / 2
        boxes.append(WallBox(x0 + ux * mid, y0 + uy * mid, yaw, b - a, wall.thickness_m, z0, z1))
    return boxes
