from __future__ import annotations

from finder.mapping.grid import OCCUPIED
from worlds.model import ObjectPose, PlacedObject, Room, World
from worlds.occupancy import ground_truth_grid, reachable_rooms
from worlds.walls import build_walls

ROOM = Room("r", "study", ((0.0, 0.0), (4.0, 0.0), (4.0, 3.0), (0.0, 3.0)))


def _obj(iid: str, x: float, y: float, size: tuple[float, float, float], z: float = 0.0) -> PlacedObject:
    return PlacedObject(iid, "table", "prim:table", ObjectPose(x, y, 0.0, z), size, "r")


def test_grid_marks_walls_outside_and_blocking_objects() -> None:
    table = _obj("table_1", 2.0, 1.5, (1.0, 1.0, 0.75))
    cup_high = _obj("table_2", 1.0, 1.0, (0.2, 0.2, 0.1), z=0.75)  # above the robot's band
    world = World((ROOM,), build_walls((ROOM,)), (), (table, cup_high))
    grid = ground_truth_grid(world, 0.05)
    occ = grid.data == OCCUPIED

    def at(x: float, y: float) -> bool:
        r, c = grid.spec.world_to_cell(x, y)
        return bool(occ[r, c])

    assert at(2.0, 1.5) and at(1.53, 1.03) and not at(1.45, 1.5)
    assert not at(1.0, 1.0)  # the raised object does not block
    assert at(-0.1, 1.5) and at(4.15, 1.5) and at(-0.5, -0.5)  # walls and outside
    # Free area: 4 x 3 m room minus the 1 x 1 m table = 11 m^2 = 4400 cells of 0.05 m.
    free = (grid.data == 0).sum()
    assert free == 4400


def test_reachability_fails_when_a_gap_is_narrower_than_the_robot() -> None:
    blocker = _obj("table_1", 2.0, 1.3, (0.6, 2.6, 0.75))  # leaves 0.2 m above it and none below
    world = World((ROOM, Room("s", "hallway", ((4.0, 0.0), (6.0, 0.0), (6.0, 3.0), (4.0, 3.0)))), (), (),
                  (blocker,))
    world = World(world.rooms, build_walls(world.rooms), (), (blocker,))
    assert reachable_rooms(world, 0.18) == {"r": True, "s": False}  # no door between them
