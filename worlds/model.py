"""The ``World``: rooms, walls, doors and objects as plain frozen data (metres, radians, z up).

Conventions:

* Room polygons are simple and axis-aligned (rectangles and L shapes; the generator writes them
  counter-clockwise, a file may use either orientation) and tile the house: neighbouring rooms
  share edges (``worlds.validation`` checks all but the tiling; ``worlds.limits`` bounds every
  number). Walls are centred on shared edges; exterior walls lie outside the house outline (their
  inner face on the outline).
* A door is an opening cut into one wall: ``center_*`` on the wall's centre line, ``width_m``
  along the wall, from the floor up to ``height_m``.
* An object's pose is its footprint centre (x, y), its yaw and the z of its base (0 on the
  floor, the receptacle's drop-on-top height when it stands on another object). At yaw 0 its
  width runs along x, its depth along y, and its front faces -y.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

Point = tuple[float, float]

ROOM_TYPES: tuple[str, ...] = (
    "living room",
    "kitchen",
    "dining room",
    "bedroom",
    "bathroom",
    "study",
    "hallway",
    "lounge",
)

WALL_HEIGHT_M = 2.5


@dataclass(frozen=True)
class Room:
    room_id: str
    room_type: str
    polygon: tuple[Point, ...]

    @property
    def area_m2(self) -> float:
        return polygon_area(self.polygon)

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """(min_x, min_y, max_x, max_y)."""
        xs = [p[0] for p in self.polygon]
        ys = [p[1] for p in self.polygon]
        return min(xs), min(ys), max(xs), max(ys)


@dataclass(frozen=True)
class Wall:
    """A straight wall from ``start`` to ``end`` (centre line), ``rooms`` on its two sides."""

    wall_id: str
    start: Point
    end: Point
    thickness_m: float
    height_m: float = WALL_HEIGHT_M
    exterior: bool = False
    rooms: tuple[str, ...] = ()

    @property
    def length_m(self) -> float:
        return math.dist(self.start, self.end)

    @property
    def yaw_rad(self) -> float:
        """The direction from ``start`` to ``end``."""
        return math.atan2(self.end[1] - self.start[1], self.end[0] - self.start[0])


@dataclass(frozen=True)
class Door:
    """An opening in wall ``wall_id`` joining ``rooms`` (two room ids)."""

    door_id: str
    wall_id: str
    center_x_m: float
    center_y_m: float
    width_m: float
    rooms: tuple[str, str]
    height_m: float = 2.05


@dataclass(frozen=True)
class ObjectPose:
    x_m: float
    y_m: float
    yaw_rad: float
    z_m: float = 0.0


@dataclass(frozen=True)
class PlacedObject:
    """One object instance. ``size_m`` = (width, depth, height) of its bounding box in metres.

    ``support_id`` names the instance it stands on (``None`` on the floor).
    """

    instance_id: str
    category: str
    asset_id: str
    pose: ObjectPose
    size_m: tuple[float, float, float]
    room_id: str
    support_id: str | None = None

    @property
    def top_z_m(self) -> float:
        return self.pose.z_m + self.size_m[2]


@dataclass(frozen=True)
class WorldMetadata:
    seed: int | None
    generator_version: str
    layout: str = "semantic"  # "semantic" | "shuffled" | "preset"
    name: str = ""
    notes: str = ""


@dataclass(frozen=True)
class World:
    rooms: tuple[Room, ...]
    walls: tuple[Wall, ...]
    doors: tuple[Door, ...]
    objects: tuple[PlacedObject, ...]
    metadata: WorldMetadata = field(default_factory=lambda: WorldMetadata(None, "manual"))

    @property
    def area_m2(self) -> float:
        return sum(r.area_m2 for r in self.rooms)

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """Bounds of the rooms and walls (min_x, min_y, max_x, max_y)."""
        xs: list[float] = []
        ys: list[float] = []
        for r in self.rooms:
            xs.extend(p[0] for p in r.polygon)
            ys.extend(p[1] for p in r.polygon)
        pad = max((w.thickness_m for w in self.walls), default=0.0)
        return min(xs) - pad, min(ys) - pad, max(xs) + pad, max(ys) + pad

    def room(self, room_id: str) -> Room:
        for r in self.rooms:
            if r.room_id == room_id:
                return r
        raise KeyError(room_id)

    def objects_in(self, room_id: str) -> tuple[PlacedObject, ...]:
        return tuple(o for o in self.objects if o.room_id == room_id)


def signed_area(polygon: tuple[Point, ...]) -> float:
    """The shoelace formula: positive for a counter-clockwise polygon."""
    return sum(x0 * y1 - x1 * y0 for (x0, y0), (x1, y1) in zip(polygon, polygon[1:] + polygon[:1], strict=True)) / 2


def polygon_area(polygon: tuple[Point, ...]) -> float:
    return abs(signed_area(polygon))
