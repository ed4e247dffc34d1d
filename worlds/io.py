"""The versioned JSON world file: save, load (with validation) and exact round trips.

Format ``finder-world`` version 1, hand-editable::

    {"format": "finder-world", "version": 1,
     "metadata": {"seed": 3, "generator_version": "...", "layout": "semantic", "name": "", "notes": ""},
     "rooms":   [{"id": "kitchen_1", "type": "kitchen", "polygon": [[x, y], ...]}],
     "walls":   [{"id": "wall_0", "start": [x, y], "end": [x, y], "thickness_m": 0.1,
                  "height_m": 2.5, "exterior": false, "rooms": ["kitchen_1", "hallway_1"]}],
     "doors":   [{"id": "door_0", "wall": "wall_0", "center": [x, y], "width_m": 0.9,
                  "height_m": 2.05, "rooms": ["kitchen_1", "hallway_1"]}],
     "objects": [{"id": "chair_1", "category": "chair", "asset": "prim:chair", "room": "kitchen_1",
                  "pose": {"x_m": 1.0, "y_m": 2.0, "yaw_rad": 0.0, "z_m": 0.0},
                  "size_m": [0.45, 0.5, 0.9], "support": null}]}

Categories may be written as synonyms ("couch"); they are stored canonical ("sofa").
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

from finder.errors import read_bounded, short_repr, strict_json_hooks
from finder.vocabulary import canonical_name
from worlds.limits import (
    MAX_DOORS,
    MAX_FILE_BYTES,
    MAX_OBJECTS,
    MAX_POLYGON_VERTICES,
    MAX_ROOMS,
    MAX_WALLS,
    WorldFileError,
)
from worlds.model import Door, ObjectPose, PlacedObject, Room, Wall, World, WorldMetadata
from worlds.validation import validate_world

FORMAT_NAME = "finder-world"
FORMAT_VERSION = 1
MAX_INT_DIGITS = 400  # an integer literal longer than this is refused while parsing (a float tops out at 309)
MAX_ITEMS = {"rooms": MAX_ROOMS, "walls": MAX_WALLS, "doors": MAX_DOORS, "objects": MAX_OBJECTS}


def world_to_dict(world: World) -> dict[str, Any]:
    m = world.metadata
    return {
        "format": FORMAT_NAME,
        "version": FORMAT_VERSION,
        "metadata": {"seed": m.seed, "generator_version": m.generator_version, "layout": m.layout,
                     "name": m.name, "notes": m.notes},
        "rooms": [{"id": r.room_id, "type": r.room_type, "polygon": [list(p) for p in r.polygon]}
                  for r in world.rooms],
        "walls": [{"id": w.wall_id, "start": list(w.start), "end": list(w.end), "thickness_m": w.thickness_m,
                   "height_m": w.height_m, "exterior": w.exterior, "rooms": list(w.rooms)} for w in world.walls],
        "doors": [{"id": d.door_id, "wall": d.wall_id, "center": [d.center_x_m, d.center_y_m],
                   "width_m": d.width_m, "height_m": d.height_m, "rooms": list(d.rooms)} for d in world.doors],
        "objects": [{"id": o.instance_id, "category": o.category, "asset": o.asset_id, "room": o.room_id,
                     "pose": {"x_m": o.pose.x_m, "y_m": o.pose.y_m, "yaw_rad": o.pose.yaw_rad, "z_m": o.pose.z_m},
                     "size_m": list(o.size_m), "support": o.support_id} for o in world.objects],
    }


def world_digest(world: World) -> str:
    """16 hex digits of SHA-256 over the world's canonical JSON: equal digests, equal worlds."""
    canonical = json.dumps(world_to_dict(world), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(canonical.encode("utf-8")).hexdigest()[:16]


def save_world(world: World, path: Path) -> None:
    path.write_text(json.dumps(world_to_dict(world), indent=1) + "\n", encoding="utf-8")


def load_world(path: Path) -> World:
    """Read, parse and validate a world file; :class:`WorldFileError` names what is wrong."""
    raw = read_bounded(path, MAX_FILE_BYTES, WorldFileError, "world file")
    return world_from_json(raw, str(path))


def world_from_json(text: str | bytes, source: str = "<string>") -> World:
    """Parse and validate the text (or UTF-8 bytes) of a world file. Strict JSON: the literals NaN and
    Infinity are refused, and a number too large for a float is reported with the field it is in."""
    if len(text) > MAX_FILE_BYTES:
        raise WorldFileError(f"{source}: {len(text)} bytes, more than the {MAX_FILE_BYTES} a world file may hold")
    try:
        if isinstance(text, bytes):
            text = text.decode("utf-8")
        data = json.loads(text, **strict_json_hooks(WorldFileError, "world file", MAX_INT_DIGITS))
    except UnicodeDecodeError as error:
        raise WorldFileError(f"{source}: not UTF-8 text (byte {error.start} cannot be decoded)") from error
    except WorldFileError as error:
        raise WorldFileError(f"{source}: {error}") from error
    except json.JSONDecodeError as error:
        raise WorldFileError(f"{source}: malformed JSON at line {error.lineno} column {error.colno}: "
                             f"{error.msg}") from error
    except (ValueError, RecursionError) as error:  # e.g. lists nested thousands deep
        raise WorldFileError(f"{source}: malformed JSON ({type(error).__name__})") from error
    return world_from_dict(data)


def _as_float(value: Any) -> float | None:
    """``float(value)`` for an int or float (not a bool), or None (also for an integer beyond a float)."""
    if not isinstance(value, int | float) or isinstance(value, bool):
        return None
    try:
        return float(value)
    except OverflowError:
        return None


class _Reader:
    """Typed field access that reports the JSON path of a bad or missing field."""

    def __init__(self, data: Any, path: str) -> None:
        if not isinstance(data, dict):
            raise WorldFileError(f"{path}: expected an object, got {type(data).__name__}")
        self.data, self.path = data, path

    def get(self, key: str, kind: type | tuple[type, ...], default: Any = ...) -> Any:
        if key not in self.data:
            if default is ...:
                raise WorldFileError(f"{self.path}.{key}: missing field")
            return default
        value = self.data[key]
        kinds = kind if isinstance(kind, tuple) else (kind,)
        if float in kinds and isinstance(value, int) and not isinstance(value, bool):
            as_float = _as_float(value)
            if as_float is None:
                raise WorldFileError(f"{self.path}.{key}: expected a finite number, got {short_repr(value)}")
            value = as_float
        if not isinstance(value, kinds) or (isinstance(value, bool) and bool not in kinds):
            raise WorldFileError(f"{self.path}.{key}: expected {_kind_name(kind)}, got {short_repr(value)}")
        return value

    def floats(self, key: str, n: int | None = None) -> tuple[float, ...]:
        raw = self.get(key, list)
        if n is not None and len(raw) != n:
            raise WorldFileError(f"{self.path}.{key}: expected {n} numbers, got {len(raw)}")
        values = [_as_float(v) for v in raw]
        if any(v is None for v in values):
            raise WorldFileError(f"{self.path}.{key}: expected numbers, got {short_repr(raw)}")
        return tuple(v for v in values if v is not None)

    def strings(self, key: str) -> tuple[str, ...]:
        raw = self.get(key, list)
        if not all(isinstance(v, str) for v in raw):
            raise WorldFileError(f"{self.path}.{key}: expected a list of strings, got {short_repr(raw)}")
        return tuple(raw)


def _kind_name(kind: type | tuple[type, ...]) -> str:
    kinds = kind if isinstance(kind, tuple) else (kind,)
    return " or ".join({"str": "a string", "float": "a number", "int": "an integer", "bool": "true/false",
                        "list": "a list", "dict": "an object", "NoneType": "null"}.get(k.__name__, k.__name__)
                       for k in kinds)


def _items(top: _Reader, key: str) -> list[_Reader]:
    raw = top.get(key, list)
    if len(raw) > MAX_ITEMS[key]:
        raise WorldFileError(f"{key}: {len(raw)} entries, more than the {MAX_ITEMS[key]} a world may hold")
    return [_Reader(item, f"{key}[{i}]") for i, item in enumerate(raw)]


def world_from_dict(data: Any) -> World:
    top = _Reader(data, "world")
    if top.get("format", str) != FORMAT_NAME:
        raise WorldFileError(f"format: expected {FORMAT_NAME!r}, got {short_repr(data.get('format'))}")
    version = top.get("version", int)
    if version != FORMAT_VERSION:
        raise WorldFileError(f"version: unknown world file version {short_repr(version)} "
                             f"(this build reads {FORMAT_VERSION})")
    meta = _Reader(top.get("metadata", dict), "metadata")
    metadata = WorldMetadata(meta.get("seed", (int, type(None)), None), meta.get("generator_version", str, "manual"),
                             meta.get("layout", str, "semantic"), meta.get("name", str, ""), meta.get("notes", str, ""))
    rooms = tuple(_room(r) for r in _items(top, "rooms"))
    walls = tuple(_wall(w) for w in _items(top, "walls"))
    doors = tuple(_door(d) for d in _items(top, "doors"))
    objects = tuple(_object(o) for o in _items(top, "objects"))
    world = World(rooms, walls, doors, objects, metadata)
    validate_world(world)
    return world


def _points(r: _Reader, key: str) -> tuple[tuple[float, float], ...]:
    raw = r.get(key, list)
    if len(raw) > MAX_POLYGON_VERTICES:
        raise WorldFileError(f"{r.path}.{key}: {len(raw)} vertices, more than the {MAX_POLYGON_VERTICES} "
                             f"a room may have")
    out = []
    for i, p in enumerate(raw):
        x = y = None
        if isinstance(p, list) and len(p) == 2:
            x, y = _as_float(p[0]), _as_float(p[1])
        if x is None or y is None:
            raise WorldFileError(f"{r.path}.{key}[{i}]: expected [x, y] of numbers, got {short_repr(p)}")
        out.append((x, y))
    return tuple(out)


def _room(r: _Reader) -> Room:
    return Room(r.get("id", str), r.get("type", str), _points(r, "polygon"))


def _pair(values: tuple[float, ...]) -> tuple[float, float]:
    return (values[0], values[1])


def _wall(r: _Reader) -> Wall:
    return Wall(r.get("id", str), _pair(r.floats("start", 2)), _pair(r.floats("end", 2)), r.get("thickness_m", float),
                r.get("height_m", float, 2.5), r.get("exterior", bool, False), r.strings("rooms"))


def _door(r: _Reader) -> Door:
    rooms = r.strings("rooms")
    if len(rooms) != 2:
        raise WorldFileError(f"{r.path}.rooms: a door joins exactly two rooms, got {short_repr(list(rooms))}")
    cx, cy = r.floats("center", 2)
    return Door(r.get("id", str), r.get("wall", str), cx, cy, r.get("width_m", float), (rooms[0], rooms[1]),
                r.get("height_m", float, 2.05))


def _object(r: _Reader) -> PlacedObject:
    label = r.get("category", str)
    category = canonical_name(label)
    if category is None:
        raise WorldFileError(f"{r.path}.category: unknown category {short_repr(label)} (see finder.vocabulary)")
    pose = _Reader(r.get("pose", dict), f"{r.path}.pose")
    w, d, h = r.floats("size_m", 3)
    return PlacedObject(
        r.get("id", str), category, r.get("asset", str),
        ObjectPose(pose.get("x_m", float), pose.get("y_m", float), pose.get("yaw_rad", float),
                   pose.get("z_m", float, 0.0)),
        (w, d, h), r.get("room", str), r.get("support", (str, type(None)), None),
    )
