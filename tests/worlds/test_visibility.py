"""Portal visibility over floor plans built by hand: which rooms a camera may see into."""

from __future__ import annotations

import math

import numpy as np
import pytest

from worlds.model import Door, Room, Wall, World
from worlds.visibility import ANGLE_PAD_RAD, PORTAL_PAD_M, RoomVisibility, view_cone
from worlds.walls import build_walls, door_in_wall

A = Room("a", "kitchen", ((0.0, 0.0), (4.0, 0.0), (4.0, 3.0), (0.0, 3.0)))
B = Room("b", "hallway", ((4.0, 0.0), (7.0, 0.0), (7.0, 3.0), (4.0, 3.0)))
C = Room("c", "bedroom", ((7.0, 0.0), (10.0, 0.0), (10.0, 3.0), (7.0, 3.0)))
HALF_KINECT = math.radians(28.5)


def _world(rooms: tuple[Room, ...], doors: dict[float, float]) -> World:
    """Rooms in a row; ``doors`` maps the x of an interior wall to a door's centre y (1 m wide)."""
    walls = build_walls(rooms)
    placed: list[Door] = []
    for x, y in doors.items():
        wall = next(w for w in walls if not w.exterior and w.start[0] == x == w.end[0])
        ids = tuple(wall.rooms)
        placed.append(door_in_wall(wall, f"d{len(placed)}", y - min(wall.start[1], wall.end[1]), 1.0, (ids[0], ids[1])))
    return World(rooms, walls, tuple(placed), ())


def _rooms(vis: RoomVisibility, seen: dict[int, list[tuple[float, float]]] | None) -> set[str] | None:
    return None if seen is None else {vis.world.rooms[i].room_id for i in seen}


def test_a_door_is_the_one_portal_and_it_is_padded() -> None:
    vis = RoomVisibility(_world((A, B), {4.0: 1.5}))
    (portal,) = vis.portals[0]
    assert portal.to == frozenset({1})
    ys = sorted((portal.a[1], portal.b[1]))
    assert portal.a[0] == pytest.approx(4.0) and portal.b[0] == pytest.approx(4.0)
    assert ys == pytest.approx([1.0 - PORTAL_PAD_M, 2.0 + PORTAL_PAD_M])
    assert len(vis.portals[1]) == 1 and vis.portals[1][0].to == frozenset({0})


def test_the_room_beyond_a_door_is_seen_only_when_the_door_is_in_the_field_of_view() -> None:
    vis = RoomVisibility(_world((A, B), {4.0: 1.5}))
    assert _rooms(vis, vis.visible_rooms(2.0, 1.5, 0.3, 0.0, HALF_KINECT)) == {"a", "b"}
    assert _rooms(vis, vis.visible_rooms(2.0, 1.5, 0.3, math.pi, HALF_KINECT)) == {"a"}
    # From (2, 0.2) the door spans bearings 18-41 deg: looking along the wall (90 deg) misses it.
    assert _rooms(vis, vis.visible_rooms(2.0, 0.2, 0.3, math.radians(90.0), HALF_KINECT)) == {"a"}
    assert _rooms(vis, vis.visible_rooms(2.0, 0.2, 0.3, math.radians(60.0), HALF_KINECT)) == {"a", "b"}


def test_the_angles_through_a_door_are_the_doors_span_narrowed_by_the_view() -> None:
    vis = RoomVisibility(_world((A, B), {4.0: 1.5}))
    seen = vis.visible_rooms(2.0, 1.5, 0.3, 0.0, HALF_KINECT)
    assert seen is not None
    (span,) = seen[1]
    edge = math.atan2(0.5 + PORTAL_PAD_M, 2.0) + ANGLE_PAD_RAD  # the padded door seen from 2 m
    assert span == pytest.approx((-edge, edge))
    assert seen[0] == [(-HALF_KINECT, HALF_KINECT)]


def test_a_room_two_doors_away_is_seen_through_aligned_doors_only() -> None:
    aligned = RoomVisibility(_world((A, B, C), {4.0: 1.5, 7.0: 1.5}))
    assert _rooms(aligned, aligned.visible_rooms(1.0, 1.5, 0.3, 0.0, HALF_KINECT)) == {"a", "b", "c"}
    # The second door low in B's far wall (y 0.1-1.1): from (1, 2.5) the padded doors span -28..-8
    # and -23..-12 deg, so C is seen; from (1, 0.5), looking at 20 +- 5 deg, the first door spans
    # 8..28 deg and the second -5..7 deg: B is seen, C is not.
    offset = RoomVisibility(_world((A, B, C), {4.0: 1.5, 7.0: 0.6}))
    assert _rooms(offset, offset.visible_rooms(1.0, 2.5, 0.3, math.radians(-20.0), HALF_KINECT)) == {"a", "b", "c"}
    assert _rooms(offset, offset.visible_rooms(1.0, 0.5, 0.3, math.radians(20.0), math.radians(5.0))) == {"a", "b"}


def test_a_camera_in_the_doorway_sees_the_room_beyond_at_every_angle() -> None:
    vis = RoomVisibility(_world((A, B), {4.0: 1.5}))
    # On the wall's centre line, looking along it: every ray to the right enters B at once, though
    # the door is seen edge-on.
    seen = vis.visible_rooms(4.0, 1.5, 0.3, math.pi / 2, HALF_KINECT)
    assert seen is not None and seen[1] == [(-HALF_KINECT, HALF_KINECT)]
    # 20 cm back on A's side, rays enter B through the door only at 20 deg or more to the right.
    seen = vis.visible_rooms(3.8, 1.5, 0.3, math.pi / 2, HALF_KINECT)
    assert seen is not None
    assert seen[1] == [(-HALF_KINECT, pytest.approx(-math.atan2(0.2, 0.5 + PORTAL_PAD_M) + ANGLE_PAD_RAD))]


def test_a_boundary_without_a_wall_is_open_along_its_length() -> None:
    walls = tuple(w for w in build_walls((A, B)) if w.exterior)
    vis = RoomVisibility(World((A, B), walls, (), ()))
    (portal,) = vis.portals[0]
    assert sorted((portal.a[1], portal.b[1])) == pytest.approx([-PORTAL_PAD_M, 3.0 + PORTAL_PAD_M])
    assert _rooms(vis, vis.visible_rooms(2.0, 1.5, 0.3, 0.3, HALF_KINECT)) == {"a", "b"}


def test_when_the_argument_does_not_hold_the_answer_is_draw_everything() -> None:
    vis = RoomVisibility(_world((A, B), {4.0: 1.5}))
    assert vis.visible_rooms(2.0, 1.5, 2.48, 0.0, HALF_KINECT) is None  # near the wall tops
    assert vis.visible_rooms(-3.0, 1.5, 0.3, 0.0, HALF_KINECT) is None  # outside every room
    assert vis.visible_rooms(4.0, 0.5, 0.3, 0.0, HALF_KINECT) is None  # inside the wall
    assert vis.visible_rooms(2.0, 1.5, 0.3, 0.0, math.radians(85.0)) is None  # too wide a view
    # A door in an exterior wall leads outside, where the plan says nothing.
    walls = build_walls((A,))
    west = next(w for w in walls if w.start[0] == w.end[0] and w.start[0] < 0.0)
    world = World((A,), walls, (door_in_wall(west, "front", 1.5, 1.0, ("a", "a")),), ())
    outside = RoomVisibility(world)
    assert outside.visible_rooms(2.0, 1.5, 0.3, math.pi, HALF_KINECT) is None
    assert outside.visible_rooms(2.0, 1.5, 0.3, 0.0, HALF_KINECT) is not None


def test_low_walls_set_the_occluder_height() -> None:
    world = _world((A, B), {4.0: 1.5})
    low = World(world.rooms, tuple(Wall(w.wall_id, w.start, w.end, w.thickness_m, 1.0, w.exterior, w.rooms)
                                   for w in world.walls), world.doors, ())
    vis = RoomVisibility(low)
    assert vis.occluder_height_m == 1.0
    assert vis.visible_rooms(2.0, 1.5, 0.3, 0.0, HALF_KINECT) is not None
    assert vis.visible_rooms(2.0, 1.5, 0.98, 0.0, HALF_KINECT) is None


def _optical(yaw: float, pitch: float = 0.0, roll: float = 0.0) -> np.ndarray:
    """Optical axes (x right, y down, z forward) of a camera at ``yaw``, pitched up, rolled."""
    forward = np.array([math.cos(pitch) * math.cos(yaw), math.cos(pitch) * math.sin(yaw), math.sin(pitch)])
    left = np.array([-math.sin(yaw), math.cos(yaw), 0.0])
    up = np.cross(forward, left)
    right, down = -left, -up
    c, s = math.cos(roll), math.sin(roll)
    return np.column_stack([c * right + s * down, -s * right + c * down, forward])


def test_the_view_cone_of_a_level_camera_is_its_half_field_of_view() -> None:
    hfov, vfov = math.radians(57.0), math.radians(43.0)
    yaw, half = view_cone(_optical(0.7), hfov, vfov) or (0.0, 0.0)
    assert yaw == pytest.approx(0.7) and half == pytest.approx(hfov / 2 + ANGLE_PAD_RAD)
    # A rolled camera's corners reach further round; the cone grows to cover them.
    _, rolled = view_cone(_optical(0.7, roll=math.radians(10.0)), hfov, vfov) or (0.0, 0.0)
    assert rolled > half
    assert view_cone(_optical(0.7, pitch=math.radians(70.0)), hfov, vfov) is None
