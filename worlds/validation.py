"""Semantic checks of a World; every error names the offending field."""

from __future__ import annotations

from finder.errors import FinderError
from finder.vocabulary import canonical_name
from worlds.geometry2d import point_in_polygon
from worlds.model import ROOM_TYPES, Wall, World
from worlds.placement import collides


class WorldFileError(FinderError, ValueError):
    """A world file or World that is malformed or physically impossible (names the field)."""


def _unique(ids: list[str], what: str) -> None:
    seen: set[str] = set()
    for i, rid in enumerate(ids):
        if rid in seen:
            raise WorldFileError(f"{what}[{i}].id: duplicate id {rid!r}")
        seen.add(rid)


def validate_world(world: World) -> None:
    """Raise :class:`WorldFileError` on the first problem found."""
    _unique([r.room_id for r in world.rooms], "rooms")
    _unique([w.wall_id for w in world.walls], "walls")
    _unique([d.door_id for d in world.doors], "doors")
    _unique([o.instance_id for o in world.objects], "objects")
    if not world.rooms:
        raise WorldFileError("rooms: a world needs at least one room")
    room_ids = {r.room_id for r in world.rooms}
    for i, room in enumerate(world.rooms):
        if room.room_type not in ROOM_TYPES:
            raise WorldFileError(f"rooms[{i}].type: unknown room type {room.room_type!r} "
                                 f"(known: {', '.join(ROOM_TYPES)})")
        if len(room.polygon) < 3 or room.area_m2 <= 0.0:
            raise WorldFileError(f"rooms[{i}].polygon: needs at least 3 vertices and a positive area")
    wall_ids = {w.wall_id for w in world.walls}
    walls_by_id = {w.wall_id: w for w in world.walls}
    for i, wall in enumerate(world.walls):
        if wall.thickness_m <= 0.0 or wall.height_m <= 0.0 or wall.length_m <= 0.0:
            raise WorldFileError(f"walls[{i}]: thickness, height and length must be positive")
    for i, door in enumerate(world.doors):
        if door.wall_id not in wall_ids:
            raise WorldFileError(f"doors[{i}].wall: unknown wall {door.wall_id!r}")
        bad = [r for r in door.rooms if r not in room_ids]
        if bad:
            raise WorldFileError(f"doors[{i}].rooms: unknown room(s) {bad}")
        if door.width_m <= 0.0:
            raise WorldFileError(f"doors[{i}].width_m: must be positive, got {door.width_m}")
        wall = walls_by_id[door.wall_id]
        if not _on_wall(door.center_x_m, door.center_y_m, door.width_m, wall):
            raise WorldFileError(f"doors[{i}].center: ({door.center_x_m:.2f}, {door.center_y_m:.2f}) with width "
                                 f"{door.width_m} m does not fit on wall {wall.wall_id!r}")
    _validate_objects(world, room_ids)


def _validate_objects(world: World, room_ids: set[str]) -> None:
    ids = {o.instance_id for o in world.objects}
    for i, obj in enumerate(world.objects):
        if canonical_name(obj.category) != obj.category:
            raise WorldFileError(f"objects[{i}].category: unknown category {obj.category!r} "
                                 f"(see finder.vocabulary)")
        if any(s <= 0.0 for s in obj.size_m):
            raise WorldFileError(f"objects[{i}].size_m: every extent must be positive, got {obj.size_m}")
        if obj.room_id not in room_ids:
            raise WorldFileError(f"objects[{i}].room: unknown room {obj.room_id!r}")
        if obj.support_id is not None and obj.support_id not in ids:
            raise WorldFileError(f"objects[{i}].support: unknown object {obj.support_id!r}")
        inside = [r.room_id for r in world.rooms if point_in_polygon(obj.pose.x_m, obj.pose.y_m, r.polygon)]
        if not inside:
            raise WorldFileError(f"objects[{i}].pose: object {obj.instance_id!r} at ({obj.pose.x_m:.2f}, "
                                 f"{obj.pose.y_m:.2f}) lies outside every room")
        if obj.room_id not in inside:
            raise WorldFileError(f"objects[{i}].room: {obj.instance_id!r} is said to be in {obj.room_id!r} "
                                 f"but its centre lies in {inside[0]!r}")
    objects = list(world.objects)
    for i, obj in enumerate(objects):
        for j in range(i + 1, len(objects)):
            other = objects[j]
            if collides(obj, [other], ignore=obj.support_id):
                if other.support_id == obj.instance_id:
                    continue
                raise WorldFileError(f"objects[{i}] ({obj.instance_id!r}) overlaps objects[{j}] "
                                     f"({other.instance_id!r})")


def _on_wall(x: float, y: float, width_m: float, wall: Wall) -> bool:
    """The opening's centre lies on the wall's centre line and the opening fits within it."""
    (x0, y0), (x1, y1) = wall.start, wall.end
    length = wall.length_m
    ux, uy = (x1 - x0) / length, (y1 - y0) / length
    along = (x - x0) * ux + (y - y0) * uy
    across = abs(-(x - x0) * uy + (y - y0) * ux)
    return across <= wall.thickness_m / 2 + 1e-6 and width_m / 2 - 1e-6 <= along <= length - width_m / 2 + 1e-6
