"""The ``shuffled`` control layout: the same objects, uniformly at random over the free floor.

Room types are ignored: every object (including the small ones that stood on receptacles)
goes to a uniformly drawn free floor position with a uniform yaw, subject only to the
physical rules (no interpenetration, doorways and walkways clear).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from worlds.furnish import FurnishConfig
from worlds.geometry2d import point_in_polygon
from worlds.model import ObjectPose, PlacedObject, Room, World, WorldMetadata
from worlds.occupancy import BlockingBand, ReachabilityChecker, world_grid_spec
from worlds.placement import Obstacles, floor_ok


def _random_point(world: World, rng: np.random.Generator) -> tuple[float, float, Room] | None:
    x0, y0, x1, y1 = world.bounds
    for _ in range(50):
        x, y = float(rng.uniform(x0, x1)), float(rng.uniform(y0, y1))
        for room in world.rooms:
            if point_in_polygon(x, y, room.polygon):
                return x, y, room
    return None


def shuffle_layout(
    world: World, rng: np.random.Generator, config: FurnishConfig | None = None, attempts: int = 5,
    tries_per_object: int = 300,
) -> World | None:
    """A copy of ``world`` with every object moved to a random free floor pose (None on failure)."""
    cfg = config or FurnishConfig()
    skeleton = replace(world, objects=())
    obstacles = Obstacles.of(skeleton, cfg.door_clearance_m)
    checker = ReachabilityChecker(skeleton, world_grid_spec(skeleton, cfg.check_resolution_m),
                                  cfg.robot_radius_m + cfg.walkway_margin_m)
    band = BlockingBand()
    order = sorted(world.objects, key=lambda o: -o.size_m[0] * o.size_m[1])
    for _ in range(attempts):
        placed: list[PlacedObject] = []
        for obj in order:
            moved = _place_one(obj, world, rng, obstacles, checker, band, placed, tries_per_object)
            if moved is None:
                break
            placed.append(moved)
        else:
            by_id = {o.instance_id: o for o in placed}
            meta = WorldMetadata(world.metadata.seed, world.metadata.generator_version, "shuffled",
                                 world.metadata.name, world.metadata.notes)
            return replace(world, objects=tuple(by_id[o.instance_id] for o in world.objects), metadata=meta)
    return None


def _place_one(
    obj: PlacedObject, world: World, rng: np.random.Generator, obstacles: Obstacles, checker: ReachabilityChecker,
    band: BlockingBand, placed: list[PlacedObject], tries: int,
) -> PlacedObject | None:
    for _ in range(tries):
        point = _random_point(world, rng)
        if point is None:
            return None
        x, y, room = point
        yaw = float(rng.uniform(-math.pi, math.pi))
        moved = replace(obj, pose=ObjectPose(round(x, 4), round(y, 4), round(yaw, 6), 0.0),
                        room_id=room.room_id, support_id=None)
        if not floor_ok(moved, room, obstacles, placed):
            continue
        if band.blocks(moved) and not checker.all_reachable([*placed, moved]):
            continue
        return moved
    return None
