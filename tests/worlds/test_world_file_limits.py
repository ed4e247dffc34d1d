"""World files that could crash a loader or its consumers, and the bounds that
stop them (worlds.limits): each one is now a WorldFileError naming the field."""

from __future__ import annotations

import copy
import dataclasses
import json
import math
from pathlib import Path
from typing import Any

import pytest

from finder.errors import ConfigError
from worlds.io import load_world, world_from_dict, world_from_json, world_to_dict
from worlds.limits import MAX_FILE_BYTES, MAX_GRID_CELLS, MAX_ROOMS, MAX_WALLS, MIN_SIZE_M
from worlds.model import ObjectPose, Room, World
from worlds.occupancy import ground_truth_grid, world_grid_spec
from worlds.validation import WorldFileError, validate_world


@pytest.fixture(scope="module")
def doc(semantic_worlds: dict[int, World]) -> dict[str, Any]:
    return json.loads(json.dumps(world_to_dict(semantic_worlds[1])))


def fails(doc: dict[str, Any], match: str) -> None:
    with pytest.raises(WorldFileError, match=match):
        world_from_dict(doc)


@pytest.mark.slow
def test_generated_worlds_stay_valid(shuffled_worlds: dict[int, World]) -> None:
    for world in shuffled_worlds.values():
        validate_world(world)  # the semantic ones: tests/worlds/test_generator.py


def test_a_wall_written_1_mm_long_is_legal(doc: dict[str, Any]) -> None:
    """Was: refused, since 4.377 - 4.376 is 1e-16 m short of 1 mm as a float; the generator writes such walls."""
    assert MIN_SIZE_M > 4.377 - 4.376
    wall = {"id": "sliver", "start": [4.376, -0.1], "end": [4.377, -0.1], "thickness_m": 0.2, "height_m": 2.5,
            "exterior": True, "rooms": [doc["rooms"][0]["id"]]}  # on top of the outer wall below the first room
    good = copy.deepcopy(doc)
    good["walls"].append(wall)
    assert world_from_dict(good).walls[-1].wall_id == "sliver"
    good["walls"][-1] = {**wall, "start": [4.3761, -0.1]}
    fails(good, rf"walls\[{len(good['walls']) - 1}\]: start and end must be at least 0.001 m apart")


def test_a_far_away_coordinate_is_refused_not_allocated(doc: dict[str, Any]) -> None:
    """Was: a MemoryError asking for 58 TiB in ground_truth_grid."""
    bad = copy.deepcopy(doc)
    bad["rooms"][0]["polygon"][1][0] = 4e6
    fails(bad, r"rooms\[0\]\.polygon\[1\]\[0\]: expected a finite number in \[-1000, 1000\]")
    bad["rooms"][0]["polygon"] = [[0, 0], [900, 0], [900, 1], [0, 1]]  # within the coordinate bound: 900 m long
    fails(bad, "more than the 350 m a world may span")


def test_infinite_and_nan_numbers_are_refused(doc: dict[str, Any]) -> None:
    """Was: an OverflowError on an infinite extent; worlds holding NaN were accepted."""
    text = json.dumps(doc)
    x = doc["walls"][0]["start"][0]
    for literal in ("Infinity", "-Infinity", "NaN"):
        with pytest.raises(WorldFileError, match=f"the JSON literal {literal} is not a number"):
            world_from_json(text.replace(json.dumps(doc["walls"][0]["start"]), f"[{literal}, 0.0]", 1))
    with pytest.raises(WorldFileError, match=r"walls\[0\]\.start\[0\]: expected a finite number"):
        world_from_json(text.replace(json.dumps(doc["walls"][0]["start"]), "[1e400, 0.0]", 1))
    bad = copy.deepcopy(doc)
    bad["walls"][0]["start"][0] = math.nan
    fails(bad, r"walls\[0\]\.start\[0\]: expected a finite number .* got nan")
    assert x == doc["walls"][0]["start"][0]


def test_an_infinite_yaw_no_longer_hits_a_math_domain_error(doc: dict[str, Any]) -> None:
    """Was: ValueError('math domain error') from math.cos(inf) in geometry2d.rect_corners, reached through the
    object-overlap check; JSON's 1e400 parses to inf."""
    text = json.dumps(doc).replace(f'"yaw_rad": {json.dumps(doc["objects"][2]["pose"]["yaw_rad"])}',
                                   '"yaw_rad": 1e400', 1)
    with pytest.raises(WorldFileError, match=r"objects\[\d+\]\.pose\.yaw_rad: expected a finite number"):
        world_from_json(text)


def test_integers_too_large_for_a_float(doc: dict[str, Any]) -> None:
    """Was: OverflowError('int too large to convert to float') in the reader."""
    bad = copy.deepcopy(doc)
    bad["objects"][0]["pose"]["x_m"] = 10**400
    fails(bad, r"objects\[0\]\.pose\.x_m: expected a finite number, got an integer of about 401 digits")
    bad = copy.deepcopy(doc)
    bad["objects"][0]["size_m"][1] = -(10**400)
    fails(bad, r"objects\[0\]\.size_m: expected numbers")
    with pytest.raises(WorldFileError, match="an integer of 5000 digits"):
        world_from_json(json.dumps(doc).replace('"version": 1', '"version": 1' + "0" * 4999))


def test_a_sofa_through_the_exterior_wall_is_refused(doc: dict[str, Any]) -> None:
    """Was accepted: its centre lay in its room. Now its footprint must stay out of the walls (1 cm slack)."""
    sofa = next(o for o in doc["objects"] if o["category"] == "sofa")
    room = next(r for r in doc["rooms"] if r["id"] == sofa["room"])
    x0, y0 = min(p[0] for p in room["polygon"]), min(p[1] for p in room["polygon"])
    x1 = max(p[0] for p in room["polygon"])
    south = [w for w in doc["walls"] if w["exterior"] and w["start"][1] == w["end"][1] < y0]
    assert south, "the sofa's room touches the south outline"
    depth = sofa["size_m"][1]
    sofa["pose"] = {"x_m": (x0 + x1) / 2, "y_m": y0 + depth / 2 - 0.15, "yaw_rad": 0.0, "z_m": 0.0}
    doc = {**doc, "objects": [sofa]}  # alone: nothing else to overlap
    fails(doc, r"objects\[0\]\.pose: the footprint of 'sofa_\d+' enters wall 'wall_\d+' by 0\.150 m")
    sofa["pose"]["y_m"] = y0 + depth / 2 - 0.005  # 5 mm into the wall: within the tolerance
    assert world_from_dict(doc).objects[0].pose.y_m == sofa["pose"]["y_m"]


def test_an_object_may_stand_in_a_doorway(doc: dict[str, Any]) -> None:
    """A door's opening is not a wall: an object in it (under the lintel) is accepted."""
    door = doc["doors"][0]
    obj = copy.deepcopy(next(o for o in doc["objects"] if o["support"] is None and max(o["size_m"][:2]) < 0.5))
    obj["pose"] = {"x_m": door["center"][0], "y_m": door["center"][1], "yaw_rad": 0.0, "z_m": 0.0}
    obj["room"] = door["rooms"][0]
    world_from_dict({**doc, "objects": [obj]})
    obj["size_m"][2] = door["height_m"] + 0.2  # taller than the opening: it enters the lintel
    with pytest.raises(WorldFileError, match="enters wall"):
        world_from_dict({**doc, "objects": [obj]})


@pytest.mark.parametrize(
    ("polygon", "match"),
    [
        ([[0, 0], [4, 0], [4, 4], [1, 5]], r"rooms\[0\]\.polygon\[2\]: the edge to the next vertex is not along x"),
        ([[0, 0], [4, 0], [4, 0], [4, 4], [0, 4]], r"rooms\[0\]\.polygon\[1\]: .* zero length"),
        ([[0, 0], [2, 0], [2, 2], [4, 2], [4, 4], [2, 4], [2, 2], [0, 2]], "must not cross or touch itself"),
        ([[0, 0], [4, 0], [4, 4], [0, 4], [0, 6], [0, 2]], "must not cross or touch itself"),  # a spike
        ([[0, 0], [4, 0], [4, 2], [-1, 2], [-1, 1], [5, 1], [5, 3], [0, 3]], "must not cross or touch itself"),
    ],
)
def test_room_polygons_must_be_simple_and_axis_aligned(doc: dict[str, Any], polygon: list[list[float]],
                                                       match: str) -> None:
    only = {**doc, "rooms": [{**doc["rooms"][0], "polygon": polygon}], "walls": [], "doors": [], "objects": []}
    fails(only, match)


def test_either_orientation_is_accepted(doc: dict[str, Any]) -> None:
    only = {**doc, "walls": [], "doors": [], "objects": [],
            "rooms": [{**doc["rooms"][0], "polygon": [[0, 0], [0, 4], [2, 4], [2, 2], [4, 2], [4, 0]]}]}
    assert world_from_dict(only).rooms[0].area_m2 == 12.0


def test_counts_and_sizes_are_bounded_before_reading(doc: dict[str, Any], tmp_path: Path) -> None:
    fails({**doc, "rooms": [doc["rooms"][0]] * (MAX_ROOMS + 1)}, f"rooms: {MAX_ROOMS + 1} entries, more than")
    fails({**doc, "walls": [None] * (MAX_WALLS + 1)}, "walls: 20001 entries")
    big = tmp_path / "big.json"
    with big.open("wb") as f:
        f.truncate(MAX_FILE_BYTES + 1)  # sparse: refused by its size, never read
    with pytest.raises(WorldFileError, match=r"more than the .* a world file may hold"):
        load_world(big)


def test_text_that_is_not_a_world(tmp_path: Path) -> None:
    cases = {b"\xff\xfe{}": "not UTF-8", b"[" * 100_000: "malformed JSON", b"": "malformed JSON",
             b'{"format": "finder-world", "version": 1': "malformed JSON at line 1"}
    for raw, match in cases.items():
        path = tmp_path / "w.json"
        path.write_bytes(raw)
        with pytest.raises(WorldFileError, match=match):
            load_world(path)


def test_odd_fields(doc: dict[str, Any]) -> None:
    for change, match in [
        (lambda d: d["walls"][0].update(thickness_m=True), r"walls\[0\]\.thickness_m: expected a number, got True"),
        (lambda d: d["metadata"].update(seed=True), "metadata.seed: expected an integer or null"),
        (lambda d: d["objects"][0].update(id=""), r"objects\[0\]\.id: expected a non-empty string"),
        (lambda d: d["objects"][0].update(id="x" * 201), r"objects\[0\]\.id: expected a non-empty string of at most"),
        (lambda d: d["walls"][0].update(rooms=["nowhere"]), r"walls\[0\]\.rooms: unknown room"),
        (lambda d: d["walls"][0].update(end=d["walls"][0]["start"]), r"walls\[0\]: start and end must be"),
        (lambda d: d["objects"][0]["pose"].update(z_m=-1.0), r"objects\[0\]\.pose\.z_m: expected a finite number"),
        (lambda d: d["objects"][0].update(size_m=[0.5, 0.5, 60.0]), r"objects\[0\]\.size_m\[2\]"),
        (lambda d: d["doors"][0].update(rooms=[d["doors"][0]["rooms"][0]] * 2), "a door joins two different rooms"),
        (lambda d: d["objects"][0].update(support=d["objects"][0]["id"]), "cannot stand on itself"),
        (lambda d: d["rooms"][0]["polygon"].__setitem__(0, [0, False]), r"rooms\[0\]\.polygon\[0\]: expected \[x, y\]"),
    ]:
        bad = copy.deepcopy(doc)
        change(bad)
        fails(bad, match)


def test_ground_truth_grid_refuses_what_it_cannot_allocate(semantic_worlds: dict[int, World]) -> None:
    """A World built in code skips the loader: the grid checks its own size and finiteness."""
    world = semantic_worlds[1]
    room = world.rooms[0]
    far = Room(room.room_id, room.room_type, ((0.0, 0.0), (1e7, 0.0), (1e7, 1.0), (0.0, 1.0)))
    with pytest.raises(WorldFileError, match=f"more than {MAX_GRID_CELLS}"):
        ground_truth_grid(World((far, *world.rooms[1:]), world.walls, world.doors, (), world.metadata))
    endless = Room(room.room_id, room.room_type, ((0.0, 0.0), (math.inf, 0.0), (math.inf, 1.0), (0.0, 1.0)))
    with pytest.raises(WorldFileError, match="not finite"):
        ground_truth_grid(World((endless,), (), (), (), world.metadata))
    with pytest.raises(ConfigError, match="resolution_m"):
        world_grid_spec(world, resolution_m=0.0)
    obj = world.objects[0]
    spun = dataclasses.replace(world, objects=(dataclasses.replace(obj, pose=ObjectPose(obj.pose.x_m, obj.pose.y_m,
                                                                                          math.inf)),))
    with pytest.raises(WorldFileError, match=r"objects\[0\]\.pose\.yaw_rad"):
        validate_world(spun)


def _fingers(k: int) -> list[tuple[float, float]]:
    """A comb of ``k`` 100 m fingers on a spine: 4k vertices, long edges overlapping in x (the sweep's worst case)."""
    pts = [(0.0, 0.0)]
    for j in range(k):
        pts += [(100.0, 2.0 * j), (100.0, 2.0 * j + 1)]
        if j < k - 1:
            pts += [(1.0, 2.0 * j + 1), (1.0, 2.0 * j + 2)]
    return [*pts, (0.0, 2.0 * k - 1)]


@pytest.mark.parametrize("k", [3, 499])  # the pure-Python sweep and the numpy one
def test_large_polygons_are_checked_fast_and_right(k: int) -> None:
    from worlds.geometry2d import rectilinear_rectangles
    from worlds.world_geometry import check_simple_rectilinear

    pts = _fingers(k)
    check_simple_rectilinear(tuple(pts), "p")
    assert sum((x1 - x0) * (y1 - y0) for x0, y0, x1, y1 in rectilinear_rectangles(tuple(pts))) == pytest.approx(
        Room("r", "hallway", tuple(pts)).area_m2)
    j = k // 2  # lift finger j's top edge into finger j + 1
    pts[2 + 4 * j] = (100.0, 2.0 * j + 2.5)
    pts[3 + 4 * j] = (1.0, 2.0 * j + 2.5)
    with pytest.raises(WorldFileError, match="must not cross or touch itself"):
        check_simple_rectilinear(tuple(pts), "p")
