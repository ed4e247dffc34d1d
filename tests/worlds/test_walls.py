from __future__ import annotations

import math

from worlds.model import Room
from worlds.walls import WallConfig, build_walls

A = Room("a", "kitchen", ((0.0, 0.0), (4.0, 0.0), (4.0, 3.0), (0.0, 3.0)))
B = Room("b", "hallway", ((4.0, 0.0), (7.0, 0.0), (7.0, 3.0), (4.0, 3.0)))


def test_two_rooms_give_one_interior_and_six_exterior_walls() -> None:
    walls = build_walls((A, B), WallConfig(0.2, 0.1))
    interior = [w for w in walls if not w.exterior]
    assert len(walls) == 7 and len(interior) == 1
    (wall,) = interior
    assert {wall.start, wall.end} == {(4.0, 0.0), (4.0, 3.0)}
    assert wall.thickness_m == 0.1 and set(wall.rooms) == {"a", "b"}
    assert all(w.height_m == 2.5 for w in walls)


def test_exterior_walls_lie_outside_the_outline() -> None:
    walls = build_walls((A, B), WallConfig(0.2, 0.1))
    bottom = [w for w in walls if w.exterior and w.start[1] == w.end[1] and w.start[1] < 0]
    assert len(bottom) == 2  # one per room: the rooms beside differ
    assert all(math.isclose(w.start[1], -0.1) for w in bottom)
    left = next(w for w in walls if w.exterior and w.start[0] == w.end[0] and w.start[0] < 1)
    assert math.isclose(left.start[0], -0.1) and left.rooms == ("a",)
    right = next(w for w in walls if w.exterior and w.start[0] == w.end[0] and w.start[0] > 6)
    assert math.isclose(right.start[0], 7.1)
