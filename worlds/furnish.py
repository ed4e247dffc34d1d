"""Furnish a floor plan by the rule tables, with rejection sampling and a walkway check."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from finder.footprint import TURTLEBOT2
from worlds.assets.catalog import AssetCatalog
from worlds.assets.spec import AssetSpec
from worlds.geometry2d import corners_in_polygon, rect_corners
from worlds.model import ObjectPose, PlacedObject, Room, World
from worlds.occupancy import BlockingBand, ReachabilityChecker, world_grid_spec
from worlds.placement import (
    Obstacles,
    collides,
    corner_pose,
    floor_ok,
    middle_pose,
    offset_pose,
    wall_pose,
)
from worlds.rules import PRIORITY, ROOM_RULES, Group, Item


@dataclass(frozen=True)
class FurnishConfig:
    wall_inset_m: float = 0.07  # half an interior wall plus a gap
    middle_clearance_m: float = 0.7
    door_clearance_m: float = 0.6
    attempts_per_group: int = 25
    check_resolution_m: float = 0.1
    robot_radius_m: float = TURTLEBOT2.furnishing_clearance_m  # 0.18 m: the Kobuki body to the cm
    walkway_margin_m: float = 0.12  # covers the coarse check grid's rasterisation error


class RoomFurnisher:
    """Places the groups of each room; holds the objects placed so far."""

    def __init__(self, skeleton: World, catalog: AssetCatalog, rng: np.random.Generator,
                 config: FurnishConfig | None = None) -> None:
        self.cfg = config or FurnishConfig()
        self.world = skeleton
        self.catalog = catalog
        self.rng = rng
        self.obstacles = Obstacles.of(skeleton, self.cfg.door_clearance_m)
        spec = world_grid_spec(skeleton, self.cfg.check_resolution_m)
        self.checker = ReachabilityChecker(skeleton, spec, self.cfg.robot_radius_m + self.cfg.walkway_margin_m)
        self.band = BlockingBand()
        self.objects: list[PlacedObject] = []
        self._counts: dict[str, int] = {}

    def furnish(self, require_priority: bool = True) -> bool:
        """Furnish every room; False if a room could not get its priority objects.

        With ``require_priority`` (the generator's use) it stops at the first such room; without,
        it furnishes every room as far as it fits (for rooms it did not lay out, e.g. a ROS map's).
        """
        complete = True
        for room in self.world.rooms:  # priority groups first, in every room
            for group in ROOM_RULES[room.room_type]:
                if _is_priority(group, room.room_type):
                    self._place_counted(room, group, self.cfg.attempts_per_group * 4)
            present = {o.category for o in self.objects if o.room_id == room.room_id}
            if not set(PRIORITY[room.room_type]) <= present:
                if require_priority:
                    return False
                complete = False
        for room in self.world.rooms:
            for group in ROOM_RULES[room.room_type]:
                if not _is_priority(group, room.room_type) and self.rng.random() < group.probability:
                    self._place_counted(room, group, self.cfg.attempts_per_group)
        return complete

    def _place_counted(self, room: Room, group: Group, attempts: int) -> None:
        n = int(self.rng.integers(group.count[0], group.count[1] + 1))
        for _ in range(n):
            if not self.place_group(room, group, attempts) and group.placement == "corner":
                self.place_group(room, replace(group, placement="wall"), attempts)

    # -- groups -------------------------------------------------------------------------------
    def place_group(self, room: Room, group: Group, attempts: int) -> bool:
        for _ in range(attempts):
            category = group.anchor[int(self.rng.integers(len(group.anchor)))]
            spec = self.catalog.choose(category, self.rng)
            placed = self._place_anchor(room, group, spec)
            if placed is None:
                continue
            members = [placed]
            if not self._place_items(room, group.items, members):
                continue
            if self._walkable(members):
                for m in members:
                    self._counts[m.category] = self._counts.get(m.category, 0) + 1
                self.objects.extend(members)
                return True
        return False

    def _walkable(self, members: list[PlacedObject]) -> bool:
        if not any(self.band.blocks(m) for m in members):
            return True
        return self.checker.all_reachable([*self.objects, *members])

    def _new(self, spec: AssetSpec, pose: ObjectPose, room: Room, support: str | None = None,
             pending: list[PlacedObject] | None = None) -> PlacedObject:
        taken = self._counts.get(spec.category, 0) + sum(1 for p in pending or [] if p.category == spec.category)
        iid = f"{spec.category.replace(' ', '_')}_{taken + 1}"
        pose = ObjectPose(round(pose.x_m, 4), round(pose.y_m, 4), round(math.remainder(pose.yaw_rad, 2 * math.pi), 6),
                          round(pose.z_m, 4))
        return PlacedObject(iid, spec.category, spec.asset_id, pose, spec.size_m, room.room_id, support)

    def _place_anchor(self, room: Room, group: Group, spec: AssetSpec) -> PlacedObject | None:
        if group.placement == "on":
            return self._place_on_receptacle(room, group, spec)
        pose = self._floor_pose(room, group.placement, spec)
        if pose is None:
            return None
        obj = self._new(spec, pose, room)
        return obj if floor_ok(obj, room, self.obstacles, self.objects) else None

    def _floor_pose(self, room: Room, placement: str, spec: AssetSpec) -> ObjectPose | None:
        inset = self.cfg.wall_inset_m
        if placement == "wall":
            return wall_pose(room, spec.size_m, inset, self.rng)
        if placement == "corner":
            return corner_pose(room, spec.size_m, inset, self.rng)
        return middle_pose(room, spec.size_m, self.cfg.middle_clearance_m, self.rng)

    def _place_on_receptacle(self, room: Room, group: Group, spec: AssetSpec) -> PlacedObject | None:
        supports = [o for o in self.objects if o.room_id == room.room_id and o.category in group.receptacles
                    and self._drop(o) is not None]
        if not supports:
            pose = wall_pose(room, spec.size_m, self.cfg.wall_inset_m, self.rng)
            obj = self._new(spec, pose, room) if pose else None
            return obj if obj and floor_ok(obj, room, self.obstacles, self.objects) else None
        support = supports[int(self.rng.integers(len(supports)))]
        return self._on_top(room, spec, support, [])

    def _drop(self, obj: PlacedObject) -> float | None:
        spec = self.catalog.by_id(obj.asset_id)
        return spec.drop_on_top_m if spec else None

    def _on_top(self, room: Room, spec: AssetSpec, support: PlacedObject,
                pending: list[PlacedObject]) -> PlacedObject | None:
        drop = self._drop(support)
        if drop is None:
            return None
        w, d, h = support.size_m
        margin = 0.02
        fw, fd = spec.size_m[0] / 2 + margin, spec.size_m[1] / 2 + margin
        if fw > w / 2 or fd > d / 2:
            return None
        lo_y = -d / 2 + fd
        hi_y = d / 2 - fd if drop >= h - 0.05 else min(0.0, d / 2 - fd)  # seats/beds: front half only
        lateral = float(self.rng.uniform(-w / 2 + fw, w / 2 - fw))
        local_y = float(self.rng.uniform(lo_y, max(lo_y, hi_y)))
        yaw = support.pose.yaw_rad + (math.pi if self.rng.random() < 0.5 and spec.category != "laptop" else 0.0)
        pose = offset_pose(support.pose, -local_y, lateral, yaw, support.pose.z_m + drop)
        obj = self._new(spec, pose, room, support.instance_id, pending)
        if collides(obj, [*self.objects, *pending], ignore=support.instance_id):
            return None
        if not corners_in_polygon(rect_corners(pose.x_m, pose.y_m, spec.size_m[0], spec.size_m[1], yaw),
                                  room.polygon):
            return None
        return obj

    # -- items relative to the anchor -----------------------------------------------------------
    def _place_items(self, room: Room, items: tuple[Item, ...], members: list[PlacedObject]) -> bool:
        refs: list[PlacedObject | None] = [members[0]]
        for item in items:
            ref = refs[item.of] if item.of < len(refs) else None
            if ref is None or self.rng.random() >= item.probability:
                refs.append(None)
                if item.required:
                    return False
                continue
            n = int(self.rng.integers(item.count[0], item.count[1] + 1))
            placed = self._place_item(room, item, ref, members, n)
            if item.required and not placed:
                return False
            refs.append(placed[0] if placed else None)
        return True

    def _place_item(self, room: Room, item: Item, ref: PlacedObject, members: list[PlacedObject],
                    n: int) -> list[PlacedObject]:
        out: list[PlacedObject] = []
        for slot in range(n if item.relation != "around" else 64):
            if len(out) >= n:
                break
            spec = self.catalog.choose(item.category, self.rng)
            if item.relation == "on_top":
                obj = None
                for _ in range(6):  # a few spots on the top before giving up
                    obj = obj or self._on_top(room, spec, ref, members)
            else:
                pose = self._relative_pose(item, ref, spec, slot)
                if pose is None:
                    break
                obj = self._new(spec, pose, room, None, members)
                if not floor_ok(obj, room, self.obstacles, [*self.objects, *members]):
                    obj = None
            if obj is not None:
                members.append(obj)
                out.append(obj)
        return out

    def _relative_pose(self, item: Item, ref: PlacedObject, spec: AssetSpec, slot: int) -> ObjectPose | None:
        rw, rd, _ = ref.size_m
        w, d, _ = spec.size_m
        gap = float(self.rng.uniform(*item.gap_m))
        yaw = ref.pose.yaw_rad
        if item.relation == "front":
            return offset_pose(ref.pose, rd / 2 + gap + d / 2, 0.0, yaw + (math.pi if item.faces else 0.0))
        if item.relation == "beside":
            side = -1.0 if slot % 2 == 0 else 1.0
            return offset_pose(ref.pose, -(rd / 2 - d / 2), side * (rw / 2 + gap + w / 2), yaw)
        if item.relation == "end":
            side = -1.0 if slot % 2 == 0 else 1.0
            return offset_pose(ref.pose, 0.0, side * (rw / 2 + gap + d / 2), yaw - side * math.pi / 2)
        return self._around_slot(ref, w, d, gap, slot)

    @staticmethod
    def _around_slot(ref: PlacedObject, w: float, d: float, gap: float, slot: int) -> ObjectPose | None:
        rw, rd, _ = ref.size_m
        per_side = max(1, int(rw // max(w + 0.1, 0.55)))
        slots: list[tuple[float, float, float]] = []
        for k in range(per_side):
            lateral = (k + 0.5) * rw / per_side - rw / 2
            slots.append((rd / 2 + gap + d / 2, lateral, math.pi))
            slots.append((-(rd / 2 + gap + d / 2), lateral, 0.0))
        slots += [(0.0, rw / 2 + gap + d / 2, -math.pi / 2), (0.0, -(rw / 2 + gap + d / 2), math.pi / 2)]
        if slot >= len(slots):
            return None
        fwd, lat, dyaw = slots[slot]
        return offset_pose(ref.pose, fwd, lat, ref.pose.yaw_rad + dyaw)


def _is_priority(group: Group, room_type: str) -> bool:
    """A certain group holding one of the room type's priority categories."""
    wanted = set(PRIORITY[room_type])
    return group.probability >= 1.0 and bool(wanted & {*group.anchor, *(i.category for i in group.items)})
