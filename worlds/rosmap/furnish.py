"""A furnished World from a ROS map: labelled rooms and objects files, furniture by the rules.

Rooms file (``--rooms-file``): a YAML list of rooms in map metres; ``type`` from
``worlds.model.ROOM_TYPES`` (``living_room`` or ``living room``), polygon edges axis-aligned, ``id``
optional; the polygons should cover the map's free space (free cells outside them become walls)::

    - {id: lounge, type: living room, polygon: [[0.0, 0.0], [5.0, 0.0], [5.0, 4.0], [0.0, 4.0]]}

Objects file (``--objects``): a YAML list; ``category`` is any name or synonym of
``finder.vocabulary``; ``yaw`` (rad) defaults to 0; ``size`` [width, depth, height] (m) to the
catalogue's first asset of the category; ``room`` to the room holding the centre. Objects stand on
the floor; furniture placed by ``--furnish`` that overlaps one of them is left out::

    - {category: backpack, x: 1.2, y: 3.4, yaw: 1.57}
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from reprlib import repr as quote  # bounded: a message quotes what it refuses
from typing import Any, Literal

import numpy as np
import yaml

from finder.numbers import finite_number
from finder.vocabulary import canonical_name
from worlds.assets.catalog import AssetCatalog, primitive_catalog
from worlds.furnish import FurnishConfig, RoomFurnisher
from worlds.geometry2d import point_in_polygon
from worlds.model import ROOM_TYPES, ObjectPose, PlacedObject, World
from worlds.placement import collides
from worlds.rosmap.map_file import RosMapError, read_ros_map
from worlds.rosmap.world import ImportConfig, RoomLabel, map_to_world
from worlds.shuffle import shuffle_layout
from worlds.validation import validate_world

Furnish = Literal["semantic", "shuffled", "none"]
FURNISH_MODES: tuple[str, ...] = ("semantic", "shuffled", "none")
FURNISH_ATTEMPTS = 3  # complete furnishings tried before the last, best-effort one


@dataclass(frozen=True)
class ObjectLabel:
    category: str
    x_m: float
    y_m: float
    yaw_rad: float = 0.0
    size_m: tuple[float, float, float] | None = None
    room_id: str | None = None


def _load_list(path: Path, what: str) -> list[dict[str, Any]]:
    try:
        data = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
    except OSError as error:
        raise RosMapError(f"cannot read {what} file {path}: {error.strerror}") from error
    except yaml.YAMLError as error:
        raise RosMapError(f"{what} file {path} is not valid YAML: {error}") from error
    if not isinstance(data, list) or not all(isinstance(e, dict) for e in data):
        raise RosMapError(f"{what} file {path} must hold a YAML list of mappings")
    return data


def _keys(entry: dict[str, Any], where: str, required: tuple[str, ...], optional: tuple[str, ...]) -> None:
    missing = [k for k in required if k not in entry]
    unknown = sorted(str(k) for k in entry if k not in required + optional)
    if missing or unknown:
        raise RosMapError(f"{where}: " + (f"missing key(s) {', '.join(missing)}" if missing else
                                          f"unknown key(s) {', '.join(unknown)}") +
                          f" (keys: {', '.join(required + optional)})")


def _finite(value: Any, where: str) -> float:
    number = finite_number(value)
    if number is None:
        raise RosMapError(f"{where} must be a finite number, got {quote(value)}")
    return number


def read_rooms_file(path: Path) -> list[RoomLabel]:
    rooms: list[RoomLabel] = []
    for i, entry in enumerate(_load_list(path, "rooms")):
        _keys(entry, f"rooms[{i}]", ("type", "polygon"), ("id",))
        room_type = str(entry["type"]).replace("_", " ")
        if room_type not in ROOM_TYPES:
            raise RosMapError(f"rooms[{i}].type: unknown room type {quote(entry['type'])} "
                              f"(known: {', '.join(ROOM_TYPES)})")
        polygon = entry["polygon"]
        if not isinstance(polygon, list) or len(polygon) < 4 or not all(
                isinstance(p, list) and len(p) == 2 for p in polygon):
            raise RosMapError(f"rooms[{i}].polygon must be a list of at least 4 [x, y] points")
        points = tuple((_finite(p[0], f"rooms[{i}].polygon"), _finite(p[1], f"rooms[{i}].polygon")) for p in polygon)
        room_id = entry.get("id")
        if room_id is not None and (not isinstance(room_id, str) or not room_id.strip()):
            raise RosMapError(f"rooms[{i}].id must be a non-empty string, got {quote(room_id)}")
        if room_id is not None and room_id in {r.room_id for r in rooms}:
            raise RosMapError(f"rooms[{i}].id: duplicate id {quote(room_id)}")
        rooms.append(RoomLabel(room_type, points, room_id))
    if not rooms:
        raise RosMapError(f"rooms file {path} lists no rooms")
    return rooms


def read_objects_file(path: Path) -> list[ObjectLabel]:
    objects = []
    for i, entry in enumerate(_load_list(path, "objects")):
        _keys(entry, f"objects[{i}]", ("category", "x", "y"), ("yaw", "size", "room"))
        size = entry.get("size")
        if size is not None:
            if not isinstance(size, list) or len(size) != 3:
                raise RosMapError(f"objects[{i}].size must be [width, depth, height] in metres, got {quote(size)}")
            size = tuple(_finite(v, f"objects[{i}].size") for v in size)
            if min(size) <= 0.0:
                raise RosMapError(f"objects[{i}].size: every extent must be positive, got {list(size)}")
        room = entry.get("room")
        objects.append(ObjectLabel(str(entry["category"]), _finite(entry["x"], f"objects[{i}].x"),
                                   _finite(entry["y"], f"objects[{i}].y"),
                                   _finite(entry.get("yaw", 0.0), f"objects[{i}].yaw"), size,
                                   None if room is None else str(room)))
    return objects


def place_user_objects(world: World, labels: list[ObjectLabel], catalog: AssetCatalog) -> World:
    """``world`` plus the user's objects; furniture overlapping them (and what stood on it) is left out."""
    taken = {o.instance_id for o in world.objects}
    user: list[PlacedObject] = []
    for i, label in enumerate(labels):
        category = canonical_name(label.category)
        if category is None:
            raise RosMapError(f"objects[{i}].category: unknown object category {quote(label.category)} "
                              "(see finder.vocabulary)")
        specs = catalog.for_category(category)
        if not specs:
            raise RosMapError(f"objects[{i}].category: the asset catalogue has no {quote(category)}")
        inside = [r.room_id for r in world.rooms if point_in_polygon(label.x_m, label.y_m, r.polygon)]
        if not inside:
            raise RosMapError(f"objects[{i}]: ({label.x_m}, {label.y_m}) lies outside every room")
        if label.room_id is not None and label.room_id not in inside:
            raise RosMapError(f"objects[{i}].room: the centre lies in {quote(inside[0])}, not {quote(label.room_id)}")
        n = 1
        while f"{category.replace(' ', '_')}_{n}" in taken:
            n += 1
        iid = f"{category.replace(' ', '_')}_{n}"
        taken.add(iid)
        obj = PlacedObject(iid, category, specs[0].asset_id, ObjectPose(label.x_m, label.y_m, label.yaw_rad),
                           label.size_m or specs[0].size_m, label.room_id or inside[0])
        for j, other in enumerate(user):
            if collides(obj, [other]):
                raise RosMapError(f"objects[{i}] ({category}) overlaps objects[{j}] ({other.category})")
        user.append(obj)
    kept = [o for o in world.objects if not collides(o, user)]
    while True:  # drop what stood on a dropped object
        ids = {o.instance_id for o in kept}
        stay = [o for o in kept if o.support_id is None or o.support_id in ids]
        if len(stay) == len(kept):
            break
        kept = stay
    return replace(world, objects=(*kept, *user))


def furnish_world(skeleton: World, mode: str, seed: int, catalog: AssetCatalog,
                  config: FurnishConfig | None = None) -> World:
    """Furniture by the rules (``semantic``), then moved at random (``shuffled``), or none."""
    if mode not in FURNISH_MODES:
        raise RosMapError(f"furnish must be one of {', '.join(FURNISH_MODES)}, got {quote(mode)}")
    if mode == "none":
        return replace(skeleton, metadata=replace(skeleton.metadata, layout="preset"))
    cfg = config or FurnishConfig()
    layout_seq, shuffle_seq = np.random.SeedSequence(seed).spawn(2)
    rng = np.random.default_rng(layout_seq)
    for attempt in range(FURNISH_ATTEMPTS + 1):
        furnisher = RoomFurnisher(skeleton, catalog, rng, cfg)
        if furnisher.furnish(require_priority=attempt < FURNISH_ATTEMPTS) or attempt == FURNISH_ATTEMPTS:
            break
    world = replace(skeleton, objects=tuple(furnisher.objects),
                    metadata=replace(skeleton.metadata, seed=seed, layout="semantic"))
    if mode == "shuffled":
        shuffled = shuffle_layout(world, np.random.default_rng(shuffle_seq), cfg)
        if shuffled is None:
            raise RosMapError(f"seed {seed}: the shuffled layout found no free floor for every object")
        world = shuffled
    return world


def import_ros_map(yaml_path: Path, rooms_file: Path | None = None, objects_file: Path | None = None,
                   furnish: str = "semantic", seed: int = 0, catalog: AssetCatalog | None = None,
                   config: ImportConfig | None = None) -> World:
    """Read a map_server map and make it a validated, furnished World."""
    cat = catalog or primitive_catalog()
    rooms = read_rooms_file(rooms_file) if rooms_file is not None else None
    objects = read_objects_file(objects_file) if objects_file is not None else []
    skeleton = map_to_world(read_ros_map(yaml_path), rooms, config)
    world = place_user_objects(furnish_world(skeleton, furnish, seed, cat), objects, cat)
    validate_world(world)
    return world
