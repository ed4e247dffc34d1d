"""Preset ``lab``: modelled on the Finder paper's real-world building.

The paper (Sec. V) describes an object-dense multi-area indoor building of 121.5 m^2 with a
lounge area, a study area and a fireplace area, holding the targets garbage bin, fireplace,
laptop, shoes, backpack, lamp and umbrella. Here: a 13.5 m x 9 m floor; the lounge takes the
west 6 m, the study the north-east and the fireplace area the south-east, joined by 1.2 m
openings. Furniture is hand placed against named walls so that it adapts to the asset sizes
of either library (real or primitive).

This module builds the world; episodes load the shipped file ``worlds/presets/lab.json``, which
``python -m worlds.presets.lab`` rewrites (furnished from the real models where installed; without
them an episode draws each object as a primitive of the recorded size).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from worlds.assets.catalog import AssetCatalog, primitive_catalog
from worlds.model import ObjectPose, PlacedObject, Room, World, WorldMetadata
from worlds.placement import offset_pose, yaw_facing
from worlds.validation import validate_world
from worlds.walls import build_walls, door_in_wall, shared_walls

LAB_SIZE_M = (13.5, 9.0)
INSET_M = 0.08
ROOMS = (
    Room("lounge_area", "lounge", ((0.0, 0.0), (6.0, 0.0), (6.0, 9.0), (0.0, 9.0))),
    Room("study_area", "study", ((6.0, 4.5), (13.5, 4.5), (13.5, 9.0), (6.0, 9.0))),
    Room("fireplace_area", "living room", ((6.0, 0.0), (13.5, 0.0), (13.5, 4.5), (6.0, 4.5))),
)
_FACING = {"s": (0.0, 1.0), "n": (0.0, -1.0), "w": (1.0, 0.0), "e": (-1.0, 0.0)}


@dataclass
class _Builder:
    catalog: AssetCatalog
    objects: list[PlacedObject]

    def _spec_size(self, category: str) -> tuple[str, tuple[float, float, float]]:
        spec = self.catalog.for_category(category)[0]
        return spec.asset_id, spec.size_m

    def _add(self, category: str, pose: ObjectPose, room: str, support: str | None = None) -> PlacedObject:
        asset_id, size = self._spec_size(category)
        n = sum(o.category == category for o in self.objects) + 1
        pose = ObjectPose(round(pose.x_m, 4), round(pose.y_m, 4), round(math.remainder(pose.yaw_rad, 2 * math.pi), 6),
                          round(pose.z_m, 4))
        obj = PlacedObject(f"{category.replace(' ', '_')}_{n}", category, asset_id, pose, size, room, support)
        self.objects.append(obj)
        return obj

    def wall(self, category: str, room: Room, side: str, along_m: float) -> PlacedObject:
        """Back against the room's ``side`` wall (n/s/e/w), centred ``along_m`` along it."""
        _, (_, depth, _) = self._spec_size(category)
        x0, y0, x1, y1 = room.bounds
        off = INSET_M + depth / 2
        x, y = {"s": (along_m, y0 + off), "n": (along_m, y1 - off), "w": (x0 + off, along_m),
                "e": (x1 - off, along_m)}[side]
        return self._add(category, ObjectPose(x, y, yaw_facing(_FACING[side])), room.room_id)

    def front_of(self, category: str, ref: PlacedObject, gap_m: float, faces: bool = True,
                 lateral_m: float = 0.0) -> PlacedObject:
        _, (_, depth, _) = self._spec_size(category)
        yaw = ref.pose.yaw_rad + (math.pi if faces else 0.0)
        return self._add(category, offset_pose(ref.pose, ref.size_m[1] / 2 + gap_m + depth / 2, lateral_m, yaw),
                         ref.room_id)

    def beside(self, category: str, ref: PlacedObject, side: float, gap_m: float = 0.1) -> PlacedObject:
        _, (width, depth, _) = self._spec_size(category)
        pose = offset_pose(ref.pose, -(ref.size_m[1] / 2 - depth / 2), side * (ref.size_m[0] / 2 + gap_m + width / 2),
                           ref.pose.yaw_rad)
        return self._add(category, pose, ref.room_id)

    def end_of(self, category: str, ref: PlacedObject, side: float, gap_m: float) -> PlacedObject:
        _, (_, depth, _) = self._spec_size(category)
        pose = offset_pose(ref.pose, 0.0, side * (ref.size_m[0] / 2 + gap_m + depth / 2),
                           ref.pose.yaw_rad - side * math.pi / 2)
        return self._add(category, pose, ref.room_id)

    def on(self, category: str, support: PlacedObject, lateral_m: float = 0.0, back_m: float = 0.0) -> PlacedObject:
        spec = self.catalog.by_id(support.asset_id)
        drop = spec.drop_on_top_m if spec and spec.drop_on_top_m is not None else support.size_m[2]
        pose = offset_pose(support.pose, -back_m, lateral_m, support.pose.yaw_rad, support.pose.z_m + drop)
        return self._add(category, pose, support.room_id, support.instance_id)


def _furnish_lounge(b: _Builder, room: Room) -> None:
    stand = b.wall("tv stand", room, "n", 3.0)
    b.on("tv", stand)
    sofa = b.front_of("sofa", stand, 2.2)
    table = b.front_of("coffee table", sofa, 0.4, faces=False)
    b.on("remote", table, lateral_m=0.2)
    b.on("cup", table, lateral_m=-0.25)
    b.end_of("armchair", table, -1.0, 0.45)
    b.beside("lamp", sofa, 1.0, 0.15)
    b.wall("bookshelf", room, "w", 6.0)
    b.wall("plant", room, "n", 0.45)
    b.wall("plant", room, "n", 5.5)
    # Entrance corner (south-west): shoes, umbrella, coat rack, backpack on the floor.
    b.wall("coat rack", room, "s", 0.5)
    b.wall("shoes", room, "s", 1.3)
    b.wall("umbrella", room, "s", 1.9)
    b.wall("cabinet", room, "w", 2.2)
    b.wall("garbage bin", room, "s", 5.4)
    dining = b._add("dining table", ObjectPose(3.4, 2.2, 0.0), room.room_id)
    for side in (-1.0, 1.0):
        b.front_of("chair", dining, 0.05, lateral_m=side * 0.4)
    b.on("bowl", dining)


def _furnish_study(b: _Builder, room: Room) -> None:
    for x in (7.6, 10.2):
        desk = b.wall("desk", room, "n", x)
        b.front_of("chair", desk, 0.1)
        if x < 8.0:
            b.on("laptop", desk, lateral_m=0.15)
            b.on("cup", desk, lateral_m=-0.4)
        else:
            b.on("lamp", desk, lateral_m=0.4, back_m=0.1)
            b.on("book", desk, lateral_m=-0.3)
    b.wall("backpack", room, "n", 11.8)
    b.wall("bookshelf", room, "e", 7.6)
    b.wall("bookshelf", room, "e", 6.2)
    b.wall("garbage bin", room, "n", 13.0)
    b.wall("cabinet", room, "s", 12.2)
    b.wall("plant", room, "w", 8.5)


def _furnish_fireplace(b: _Builder, room: Room) -> None:
    fire = b.wall("fireplace", room, "s", 9.75)
    sofa = b.front_of("sofa", fire, 2.3)
    table = b.front_of("coffee table", fire, 1.0, faces=False)
    b.on("vase", table)
    b.end_of("armchair", table, -1.0, 0.4)
    b.end_of("armchair", table, 1.0, 0.4)
    b.beside("lamp", sofa, -1.0, 0.2)
    b.wall("plant", room, "s", 13.0)
    b.wall("bookshelf", room, "e", 2.2)
    b.wall("garbage bin", room, "s", 7.0)
    b.wall("table", room, "n", 12.2)


def lab_world(catalog: AssetCatalog | None = None) -> World:
    """The ``lab`` preset, furnished from ``catalog`` (real models when available)."""
    walls = build_walls(ROOMS)
    pairs = shared_walls(walls)
    doors = []
    for i, (pair, along) in enumerate(((frozenset({"lounge_area", "study_area"}), 2.25),
                                       (frozenset({"lounge_area", "fireplace_area"}), 2.25),
                                       (frozenset({"study_area", "fireplace_area"}), 1.2))):
        wall = max(pairs[pair], key=lambda w: w.length_m)
        a, b = sorted(pair)
        doors.append(door_in_wall(wall, f"door_{i}", along, 1.2, (a, b)))
    builder = _Builder(catalog or primitive_catalog(), [])
    _furnish_lounge(builder, ROOMS[0])
    _furnish_study(builder, ROOMS[1])
    _furnish_fireplace(builder, ROOMS[2])
    meta = WorldMetadata(None, "preset-lab-1", "preset", "lab",
                         "Finder paper real-world building: 121.5 m^2, lounge, study and fireplace areas")
    world = World(ROOMS, walls, tuple(doors), tuple(builder.objects), meta)
    validate_world(world)
    return world


def main() -> None:
    from worlds.assets.catalog import load_catalog
    from worlds.io import save_world
    from worlds.presets import preset_path

    catalog = load_catalog("auto")
    if not catalog.has_real_assets:
        raise SystemExit("the lab file is built from the real models: install sweethome3d-furniture first")
    save_world(lab_world(catalog), preset_path("lab"))
    print(f"wrote {preset_path('lab')}")


if __name__ == "__main__":
    main()
