"""Semantic checks of a World; every error names the offending field.

:func:`validate_world` refuses, with a :class:`WorldFileError` naming the field (``objects[3].pose.yaw_rad``):

* more rooms, walls, doors, objects or polygon vertices than :mod:`worlds.limits` allows;
* empty, over-long or duplicate ids; unknown room types and categories; references to unknown rooms,
  walls or supporting objects;
* any number that is not finite or lies outside its bound (coordinates, sizes, heights, yaws), and a
  house larger than ``MAX_EXTENT_M`` on a side;
* room polygons that are not simple, axis-aligned polygons of positive area (either orientation:
  every consumer copes with both; the generator writes them counter-clockwise; axis-aligned because
  the walls, the floor builder and the room visibility split rooms into rectangles);
* doors off their wall, objects outside every room or in another room than they say, objects that
  overlap each other, and objects whose footprint enters a solid wall box by more than
  ``WALL_OVERLAP_TOLERANCE_M`` (a door's opening is not solid).

The checks never change a World; a valid world's digest is the same before and after.
"""

from __future__ import annotations

from typing import Any

from finder.errors import short_repr
from finder.numbers import finite_number, span_text
from finder.vocabulary import canonical_name
from worlds.limits import (
    LENGTH_ROUNDING_M,
    MAX_ABS_YAW_RAD,
    MAX_COORD_M,
    MAX_DOORS,
    MAX_EXTENT_M,
    MAX_HEIGHT_M,
    MAX_ID_CHARS,
    MAX_NOTES_CHARS,
    MAX_OBJECTS,
    MAX_POLYGON_VERTICES,
    MAX_ROOMS,
    MAX_SIZE_M,
    MAX_TOTAL_VERTICES,
    MAX_WALL_ROOMS,
    MAX_WALL_THICKNESS_M,
    MAX_WALLS,
    MIN_SIZE_M,
    WorldFileError,
)
from worlds.model import ROOM_TYPES, Wall, World
from worlds.world_geometry import (
    check_objects_apart,
    check_objects_clear_of_walls,
    check_simple_rectilinear,
    rooms_containing,
)

__all__ = ["WorldFileError", "validate_world"]


def _number(value: Any, field: str, lo: float, hi: float, lo_open: bool = False) -> None:
    """A finite int or float within [lo, hi] (or (lo, hi] with ``lo_open``)."""
    if finite_number(value, lo, hi, lo_open) is None:
        span = span_text(lo, hi, lo_open)
        raise WorldFileError(f"{field}: expected a finite number in {span}, got {short_repr(value)}")


def _coord(value: Any, field: str) -> None:
    _number(value, field, -MAX_COORD_M, MAX_COORD_M)


def _text(value: Any, field: str, limit: int = MAX_ID_CHARS, empty_ok: bool = False) -> None:
    if not isinstance(value, str) or (not value and not empty_ok) or len(value) > limit:
        what = "a string" if empty_ok else "a non-empty string"
        raise WorldFileError(f"{field}: expected {what} of at most {limit} characters, got {short_repr(value)}")


def _unique(ids: list[str], what: str) -> None:
    seen: set[str] = set()
    for i, rid in enumerate(ids):
        _text(rid, f"{what}[{i}].id")
        if rid in seen:
            raise WorldFileError(f"{what}[{i}].id: duplicate id {rid!r}")
        seen.add(rid)


def check_counts(n_rooms: int, n_walls: int, n_doors: int, n_objects: int) -> None:
    """Refuse more items than the limits allow (the loader calls this before reading the items)."""
    for what, n, bound in (("rooms", n_rooms, MAX_ROOMS), ("walls", n_walls, MAX_WALLS),
                           ("doors", n_doors, MAX_DOORS), ("objects", n_objects, MAX_OBJECTS)):
        if n > bound:
            raise WorldFileError(f"{what}: {n} entries, more than the {bound} a world may hold")


def validate_world(world: World) -> None:
    """Raise :class:`WorldFileError` on the first problem found."""
    check_counts(len(world.rooms), len(world.walls), len(world.doors), len(world.objects))
    _unique([r.room_id for r in world.rooms], "rooms")
    _unique([w.wall_id for w in world.walls], "walls")
    _unique([d.door_id for d in world.doors], "doors")
    _unique([o.instance_id for o in world.objects], "objects")
    _validate_metadata(world)
    if not world.rooms:
        raise WorldFileError("rooms: a world needs at least one room")
    room_ids = {r.room_id for r in world.rooms}
    _validate_rooms(world)
    _validate_walls(world, room_ids)
    _validate_extent(world)
    _validate_doors(world, room_ids)
    _validate_objects(world, room_ids)


def _validate_metadata(world: World) -> None:
    m = world.metadata
    seed_ok = m.seed is None or (isinstance(m.seed, int) and not isinstance(m.seed, bool) and abs(m.seed) < 2**64)
    if not seed_ok:
        raise WorldFileError(f"metadata.seed: expected null or an integer below 2^64, got {short_repr(m.seed)}")
    _text(m.generator_version, "metadata.generator_version", empty_ok=True)
    _text(m.layout, "metadata.layout", empty_ok=True)
    _text(m.name, "metadata.name", empty_ok=True)
    _text(m.notes, "metadata.notes", MAX_NOTES_CHARS, empty_ok=True)


def _validate_rooms(world: World) -> None:
    total = 0
    for i, room in enumerate(world.rooms):
        if room.room_type not in ROOM_TYPES:
            raise WorldFileError(f"rooms[{i}].type: unknown room type {short_repr(room.room_type)} "
                                 f"(known: {', '.join(ROOM_TYPES)})")
        n = len(room.polygon)
        total += n
        if n > MAX_POLYGON_VERTICES or total > MAX_TOTAL_VERTICES:
            raise WorldFileError(f"rooms[{i}].polygon: {n} vertices; a room may have at most {MAX_POLYGON_VERTICES} "
                                 f"and all rooms together {MAX_TOTAL_VERTICES}")
        for k, (x, y) in enumerate(room.polygon):
            _coord(x, f"rooms[{i}].polygon[{k}][0]")
            _coord(y, f"rooms[{i}].polygon[{k}][1]")
        if n < 3 or room.area_m2 <= 0.0:
            raise WorldFileError(f"rooms[{i}].polygon: needs at least 3 vertices and a positive area")
        check_simple_rectilinear(room.polygon, f"rooms[{i}].polygon")


def _validate_walls(world: World, room_ids: set[str]) -> None:
    for i, wall in enumerate(world.walls):
        where = f"walls[{i}]"
        for k in (0, 1):
            _coord(wall.start[k], f"{where}.start[{k}]")
            _coord(wall.end[k], f"{where}.end[{k}]")
        _number(wall.thickness_m, f"{where}.thickness_m", MIN_SIZE_M, MAX_WALL_THICKNESS_M)
        _number(wall.height_m, f"{where}.height_m", 0.0, MAX_HEIGHT_M, lo_open=True)
        if not isinstance(wall.exterior, bool):
            raise WorldFileError(f"{where}.exterior: expected true/false, got {short_repr(wall.exterior)}")
        if wall.length_m < MIN_SIZE_M - LENGTH_ROUNDING_M:  # the generator writes walls of 1 mm and more
            raise WorldFileError(f"{where}: start and end must be at least {MIN_SIZE_M} m apart "
                                 f"(thickness, height and length must be positive)")
        if len(wall.rooms) > MAX_WALL_ROOMS or len(set(wall.rooms)) != len(wall.rooms):
            raise WorldFileError(f"{where}.rooms: expected up to {MAX_WALL_ROOMS} distinct room ids, "
                                 f"got {short_repr(list(wall.rooms))}")
        bad = [r for r in wall.rooms if r not in room_ids]
        if bad:
            raise WorldFileError(f"{where}.rooms: unknown room(s) {short_repr(bad)}")


def _validate_extent(world: World) -> None:
    """The world's bounds (rooms padded by the thickest wall, as the ground-truth grid covers them) and its
    walls fit in a ``MAX_EXTENT_M`` square, so that its grid at 5 cm stays under ``MAX_GRID_CELLS``."""
    x0, y0, x1, y1 = world.bounds
    for w in world.walls:
        t = w.thickness_m
        x0, x1 = min(x0, w.start[0] - t, w.end[0] - t), max(x1, w.start[0] + t, w.end[0] + t)
        y0, y1 = min(y0, w.start[1] - t, w.end[1] - t), max(y1, w.start[1] + t, w.end[1] + t)
    if x1 - x0 > MAX_EXTENT_M or y1 - y0 > MAX_EXTENT_M:
        raise WorldFileError(f"rooms: the rooms and walls span {x1 - x0:.1f} m x {y1 - y0:.1f} m, more than the "
                             f"{MAX_EXTENT_M:g} m a world may span on a side")


def _validate_doors(world: World, room_ids: set[str]) -> None:
    walls_by_id = {w.wall_id: w for w in world.walls}
    for i, door in enumerate(world.doors):
        if door.wall_id not in walls_by_id:
            raise WorldFileError(f"doors[{i}].wall: unknown wall {short_repr(door.wall_id)}")
        bad = [r for r in door.rooms if r not in room_ids]
        if bad:
            raise WorldFileError(f"doors[{i}].rooms: unknown room(s) {short_repr(bad)}")
        if len(door.rooms) != 2 or door.rooms[0] == door.rooms[1]:
            raise WorldFileError(f"doors[{i}].rooms: a door joins two different rooms, "
                                 f"got {short_repr(list(door.rooms))}")
        _coord(door.center_x_m, f"doors[{i}].center[0]")
        _coord(door.center_y_m, f"doors[{i}].center[1]")
        _number(door.width_m, f"doors[{i}].width_m", MIN_SIZE_M, MAX_EXTENT_M)  # and within its wall (below)
        _number(door.height_m, f"doors[{i}].height_m", 0.0, MAX_HEIGHT_M, lo_open=True)
        wall = walls_by_id[door.wall_id]
        if not _on_wall(door.center_x_m, door.center_y_m, door.width_m, wall):
            raise WorldFileError(f"doors[{i}].center: ({door.center_x_m:.2f}, {door.center_y_m:.2f}) with width "
                                 f"{door.width_m} m does not fit on wall {wall.wall_id!r}")


def _validate_objects(world: World, room_ids: set[str]) -> None:
    ids = {o.instance_id for o in world.objects}
    for i, obj in enumerate(world.objects):
        where = f"objects[{i}]"
        _text(obj.category, f"{where}.category")
        if canonical_name(obj.category) != obj.category:
            raise WorldFileError(f"{where}.category: unknown category {obj.category!r} (see finder.vocabulary)")
        _text(obj.asset_id, f"{where}.asset")
        for k, s in enumerate(obj.size_m):
            _number(s, f"{where}.size_m[{k}]", MIN_SIZE_M, MAX_SIZE_M)
        if len(obj.size_m) != 3:
            raise WorldFileError(f"{where}.size_m: expected [width, depth, height], got {short_repr(obj.size_m)}")
        _coord(obj.pose.x_m, f"{where}.pose.x_m")
        _coord(obj.pose.y_m, f"{where}.pose.y_m")
        _number(obj.pose.yaw_rad, f"{where}.pose.yaw_rad", -MAX_ABS_YAW_RAD, MAX_ABS_YAW_RAD)
        _number(obj.pose.z_m, f"{where}.pose.z_m", 0.0, MAX_HEIGHT_M)
        if obj.room_id not in room_ids:
            raise WorldFileError(f"{where}.room: unknown room {short_repr(obj.room_id)}")
        if obj.support_id is not None and obj.support_id not in ids:
            raise WorldFileError(f"{where}.support: unknown object {short_repr(obj.support_id)}")
        if obj.support_id == obj.instance_id:
            raise WorldFileError(f"{where}.support: {obj.instance_id!r} cannot stand on itself")
    for i, (obj, inside) in enumerate(zip(world.objects, rooms_containing(world), strict=True)):
        if not inside:
            raise WorldFileError(f"objects[{i}].pose: object {obj.instance_id!r} at ({obj.pose.x_m:.2f}, "
                                 f"{obj.pose.y_m:.2f}) lies outside every room")
        if obj.room_id not in inside:
            raise WorldFileError(f"objects[{i}].room: {obj.instance_id!r} is said to be in {obj.room_id!r} "
                                 f"but its centre lies in {inside[0]!r}")
    check_objects_apart(world.objects)
    check_objects_clear_of_walls(world)


def _on_wall(x: float, y: float, width_m: float, wall: Wall) -> bool:
    """The opening's centre lies on the wall's centre line and the opening fits within it (the wall's
    length is at least ``MIN_SIZE_M``: checked before)."""
    (x0, y0), (x1, y1) = wall.start, wall.end
    length = wall.length_m
    ux, uy = (x1 - x0) / length, (y1 - y0) / length
    along = (x - x0) * ux + (y - y0) * uy
    across = abs(-(x - x0) * uy + (y - y0) * ux)
    return across <= wall.thickness_m / 2 + 1e-6 and width_m / 2 - 1e-6 <= along <= length - width_m / 2 + 1e-6
