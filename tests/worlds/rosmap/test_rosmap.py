"""ROS map import/export: map_server's reading rules on tiny images, the room split on hand-built maps,
the shipped example, every error, and a round trip through generated houses (numbers printed)."""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np
import pytest
import yaml
from scipy import ndimage

from finder.mapping.grid import GridSpec
from twin.cli import main
from worlds.assets.catalog import primitive_catalog
from worlds.generator import generate_world
from worlds.io import load_world
from worlds.model import World
from worlds.occupancy import ground_truth_grid, inflate, room_mask, structure_mask
from worlds.rosmap.cells import cover_rectangles, trace_outline
from worlds.rosmap.furnish import ObjectLabel, import_ros_map, place_user_objects, read_objects_file, read_rooms_file
from worlds.rosmap.map_file import RosMapError, read_ros_map, save_ros_map, world_to_ros_map
from worlds.rosmap.rooms import largest_component
from worlds.rosmap.world import RoomLabel, auto_room_types, map_to_world, usable_floor
from worlds.validation import validate_world
from worlds.walls import wall_boxes

MAPS = Path(__file__).resolve().parents[3] / "worlds" / "maps"
META = {"resolution": 0.5, "origin": [1.0, 2.0, 0.0], "negate": 0, "occupied_thresh": 0.65, "free_thresh": 0.196}


def _write(tmp: Path, image: np.ndarray, name: str = "m.pgm", **meta: object) -> Path:
    assert cv2.imwrite(str(tmp / name), image)
    yaml_path = tmp / "m.yaml"
    yaml_path.write_text(yaml.safe_dump({"image": name, **META, **meta}))
    return yaml_path


# -- map_server's reading rules --------------------------------------------------------------------
TINY = np.array([[0, 254, 205, 89],
                 [90, 200, 166, 255],
                 [100, 50, 10, 230]], np.uint8)  # 4 x 3 pixels, row 0 = the top of the map


def test_trinary_thresholds_flip_rows_and_place_the_origin(tmp_path: Path) -> None:
    grid = read_ros_map(_write(tmp_path, TINY)).grid
    # p = (255 - v) / 255: 0 -> 1.0 occupied; 254 -> 0.004 free; 205 -> 0.196 (> 0.196) unknown;
    # 89 -> 0.651 occupied; 90 -> 0.647 unknown; 200 -> 0.216 unknown; 166 -> 0.349 unknown;
    # 100 -> 0.608, 50 -> 0.804 occupied, 10 -> 0.961 occupied, 230 -> 0.098 free.
    top = [100, 0, -1, 100]
    middle = [-1, -1, -1, 0]
    bottom = [-1, 100, 100, 0]
    assert grid.data.tolist() == [bottom, middle, top]  # row 0 = the image's last row = min y
    assert grid.spec == GridSpec(1.0, 2.0, 0.5, 3, 4)
    assert grid.spec.corner_to_world(0, 0) == (1.0, 2.0) and grid.spec.corner_to_world(3, 4) == (3.0, 3.5)
    assert tuple(int(v) for v in grid.spec.world_to_cell(1.0 + 3.5 * 0.5, 2.0 + 2.5 * 0.5)) == (2, 3)  # top right


def test_negate_reads_dark_as_free(tmp_path: Path) -> None:
    grid = read_ros_map(_write(tmp_path, TINY, negate=1)).grid
    # p = v / 255: 0 free, 254 occupied, 205 -> 0.804 occupied, 89 -> 0.349 unknown, 10 -> 0.039 free.
    assert grid.data[2].tolist() == [0, 100, 100, -1]
    assert grid.data[0].tolist() == [-1, -1, 0, 100]


def test_scale_mode_keeps_intermediate_values_and_transparency_is_unknown(tmp_path: Path) -> None:
    bgra = np.array([[[200, 150, 100, 255], [254, 254, 254, 0], [0, 0, 0, 255]]], np.uint8)
    grid = read_ros_map(_write(tmp_path, bgra, "m.png", mode="scale")).grid
    # (100+150+200)/3 = 150 -> p = 0.412 -> rint(100 (0.412 - 0.196) / (0.65 - 0.196)) = 48.
    assert grid.data.tolist() == [[48, -1, 100]]
    trinary = read_ros_map(_write(tmp_path, bgra, "m.png")).grid
    # Trinary averages the alpha in: (254 * 3 + 0) / 4 = 190.5 -> p = 0.253, unknown.
    assert trinary.data.tolist() == [[-1, -1, 100]]


def test_raw_mode_sixteen_bits_and_a_pgm_maxval(tmp_path: Path) -> None:
    raw = read_ros_map(_write(tmp_path, np.array([[0, 50, 100, 101, 255]], np.uint8), mode="raw")).grid
    assert raw.data.tolist() == [[0, 50, 100, -1, -1]]  # raw: the value itself when in 0..100
    wide = read_ros_map(_write(tmp_path, np.array([[0, 65535, 32768]], np.uint16))).grid
    assert wide.data.tolist() == [[100, 0, -1]]  # shade v / 65535
    (tmp_path / "odd.pgm").write_bytes(b"P5\n# maxval 1000\n3 1\n1000\n" + np.array([0, 1000, 800], ">u2").tobytes())
    (tmp_path / "odd.yaml").write_text(yaml.safe_dump({"image": "odd.pgm", **META}))
    odd = read_ros_map(tmp_path / "odd.yaml").grid
    assert odd.data.tolist() == [[100, 0, -1]]  # shade v / maxval: 800 -> p = 0.2, unknown


def test_a_quarter_turn_origin_yaw_turns_the_grid_exactly(tmp_path: Path) -> None:
    image = np.arange(12, dtype=np.uint8).reshape(3, 4) * 9  # distinct values 0..99
    for turns in range(4):
        yaw = turns * math.pi / 2
        m = read_ros_map(_write(tmp_path, image, origin=[1.0, 2.0, yaw], mode="raw"))
        c, s = round(math.cos(yaw)), round(math.sin(yaw))
        for row in range(3):
            for col in range(4):
                u, v = (col + 0.5) * 0.5, (3 - 1 - row + 0.5) * 0.5  # the pixel centre in the map's frame
                x, y = 1.0 + c * u - s * v, 2.0 + s * u + c * v
                r, cc = (int(k) for k in m.grid.spec.world_to_cell(x, y))
                assert m.grid.data[r, cc] == image[row, col]
    with pytest.raises(RosMapError, match=r"origin.*yaw"):
        read_ros_map(_write(tmp_path, image, origin=[0.0, 0.0, 0.3]))


# -- errors ------------------------------------------------------------------------------------------
@pytest.mark.parametrize(("change", "message"), [
    ({"resolution": None}, "missing key.*resolution"),
    ({"colour": 1}, "unknown key.*colour"),
    ({"resolution": 0.0}, "'resolution' must be positive"),
    ({"resolution": float("nan")}, "'resolution' must be a finite number"),
    ({"resolution": "fine"}, "'resolution' must be a finite number"),
    ({"occupied_thresh": 1.5}, "'occupied_thresh' must lie in"),
    ({"free_thresh": -0.1}, "'free_thresh' must lie in"),
    ({"free_thresh": 0.7}, "'free_thresh' .* must be below 'occupied_thresh'"),
    ({"origin": [0.0, 0.0]}, "'origin' must be three finite numbers"),
    ({"negate": 2}, "'negate' must be 0 or 1"),
    ({"mode": "ternary"}, "'mode' must be one of"),
    ({"image": ""}, "'image' must name"),
    ({"image": "missing.pgm"}, "does not exist"),
])
def test_bad_map_yaml_names_the_field(tmp_path: Path, change: dict[str, object], message: str) -> None:
    path = _write(tmp_path, TINY)
    data = yaml.safe_load(path.read_text())
    for key, value in change.items():
        if value is None:
            del data[key]
        else:
            data[key] = value
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(RosMapError, match=message):
        read_ros_map(path)


def test_bad_files_and_maps(tmp_path: Path) -> None:
    with pytest.raises(RosMapError, match="cannot read map file"):
        read_ros_map(tmp_path / "none.yaml")
    (tmp_path / "list.yaml").write_text("[1, 2]")
    with pytest.raises(RosMapError, match="must be a mapping"):
        read_ros_map(tmp_path / "list.yaml")
    (tmp_path / "bad.yaml").write_text("image: [unclosed")
    with pytest.raises(RosMapError, match="not valid YAML"):
        read_ros_map(tmp_path / "bad.yaml")
    path = _write(tmp_path, TINY)
    (tmp_path / "m.pgm").write_text("not an image")
    with pytest.raises(RosMapError, match="not a readable"):
        read_ros_map(path)
    (tmp_path / "m.pgm").write_bytes(b"P5\n5000 10\n255\n")  # the header alone: refused before decoding
    with pytest.raises(RosMapError, match="too large"):
        read_ros_map(path)
    big = _write(tmp_path, np.zeros((10, 800), np.uint8), resolution=0.5)  # 400 m wide
    with pytest.raises(RosMapError, match="too large"):
        read_ros_map(big)
    walls = read_ros_map(_write(tmp_path, np.zeros((40, 40), np.uint8), resolution=0.05))
    with pytest.raises(RosMapError, match="no free space"):
        map_to_world(walls)


# -- cells ------------------------------------------------------------------------------------------
def test_outlines_and_rectangles_on_hand_drawn_regions() -> None:
    ell = np.zeros((5, 6), bool)
    ell[1:4, 1:3] = True
    ell[1, 3:5] = True  # an L: 3 rows x 2 columns and a foot of 2 more cells along the bottom row
    assert trace_outline(ell) == [(1, 1), (1, 5), (2, 5), (2, 3), (4, 3), (4, 1)]  # (row, col), counter-clockwise
    pinch = np.zeros((4, 4), bool)
    pinch[1, 1] = pinch[2, 2] = True
    with pytest.raises(ValueError, match="touches itself"):
        trace_outline(pinch)
    ring = np.ones((5, 5), bool)
    ring[2, 2] = False
    with pytest.raises(ValueError, match="holes"):
        trace_outline(ring)
    plus = np.zeros((7, 7), bool)
    plus[3, 1:6] = True
    plus[1:6, 3] = True
    rects = cover_rectangles(plus)
    assert len(rects) == 3
    cover = np.zeros(plus.shape, int)
    for r0, c0, r1, c1 in rects:
        cover[r0:r1, c0:c1] += 1
    assert (cover == plus).all()  # an exact tiling: every cell once, nothing outside


def _two_rooms(gap_m: float = 0.9) -> np.ndarray:
    """Two 3 m x 3 m rooms behind a 0.1 m wall with a ``gap_m`` doorway (0.05 m cells; image rows)."""
    image = np.full((80, 150), 205, np.uint8)  # 7.5 m x 4 m, unknown
    image[6:74, 6:144] = 0  # 0.2 m outer walls
    image[10:70, 10:70] = 254  # the rooms: 60 x 60 cells each, the wall between them in columns 70-71
    image[10:70, 72:132] = 254
    cells = round(gap_m / 0.05)
    image[40 - cells // 2:40 - cells // 2 + cells, 70:72] = 254
    return image


def test_two_rooms_and_one_doorway(tmp_path: Path) -> None:
    ros_map = read_ros_map(_write(tmp_path, _two_rooms(), resolution=0.05, origin=[0.0, 0.0, 0.0]))
    world = map_to_world(ros_map)
    validate_world(world)
    assert len(world.rooms) == 2 and len(world.doors) == 1
    door = world.doors[0]
    assert door.width_m == pytest.approx(0.9) and door.height_m == pytest.approx(2.05)
    assert set(door.rooms) == {r.room_id for r in world.rooms}
    # Image rows 31..48 of 80 hold the gap: y from (80 - 49) * 0.05 = 1.55 to (80 - 31) * 0.05 = 2.45; the
    # wall (columns 70-71) is centred on x = 71 * 0.05.
    assert (door.center_x_m, door.center_y_m) == pytest.approx((3.55, 2.0))
    wall = next(w for w in world.walls if w.wall_id == door.wall_id)
    assert wall.length_m == pytest.approx(0.9) and wall.thickness_m == pytest.approx(0.1)
    boxes = wall_boxes(wall, [door])  # the wall's ends inside the jambs, and the lintel over the whole wall
    assert [(round(b.length_m, 6), b.z0_m) for b in boxes] == [(0.05, 0.0), (0.9, 2.05), (0.05, 0.0)]
    for room in world.rooms:  # 3 m x 3 m of floor plus half the doorway's depth
        assert room.area_m2 == pytest.approx(9.0 + 0.9 * 0.05)
    assert sorted(r.room_type for r in world.rooms) == ["kitchen", "living room"]
    assert (structure_mask(world, ros_map.grid.spec) == ~ros_map.free).all()  # on the map's own grid, exactly


def test_specks_and_ragged_walls_do_not_split_rooms(tmp_path: Path) -> None:
    image = _two_rooms()
    rng = np.random.default_rng(3)
    free = image == 254
    image[free & (rng.random(image.shape) < 0.005)] = 0  # occupied specks on the floor
    face = (image == 0) & (ndimage.binary_dilation(free) & ~free)
    image[face & (rng.random(image.shape) < 0.3)] = 254  # the walls' faces ragged by one cell
    ros_map = read_ros_map(_write(tmp_path, image, resolution=0.05))
    world = map_to_world(ros_map)
    validate_world(world)
    assert len(world.rooms) == 2 and [d.width_m for d in world.doors] == pytest.approx([0.9])
    assert all(len(r.polygon) <= 48 for r in world.rooms)
    floor = ~structure_mask(world, ros_map.grid.spec)
    assert not (floor & ~ros_map.free).any()  # never floor where the map is not free
    assert floor.sum() > 0.95 * ros_map.free.sum()


def test_a_room_inside_a_room_splits_the_outer_one(tmp_path: Path) -> None:
    image = np.full((200, 200), 205, np.uint8)
    image[10:190, 10:190] = 0
    image[14:186, 14:186] = 254  # an 8.6 m square room ...
    image[70:130, 70:130] = 0  # ... around a 3 m block of walls ...
    image[72:128, 72:128] = 254  # ... holding a 2.8 m room
    image[95:113, 70:72] = 254  # with a 0.9 m doorway west
    ros_map = read_ros_map(_write(tmp_path, image, resolution=0.05))
    world = map_to_world(ros_map)
    validate_world(world)
    assert len(world.rooms) == 3  # the outer room, cut along the block's lower edge, and the inner one
    doorways = [d for d in world.doors if d.height_m < 2.5]
    assert [d.width_m for d in doorways] == pytest.approx([0.9])
    assert sorted(d.width_m for d in world.doors if d.height_m == 2.5) == pytest.approx([2.8, 2.8])  # open
    assert (structure_mask(world, ros_map.grid.spec) == ~ros_map.free).all()


def test_a_wide_opening_joins_the_rooms(tmp_path: Path) -> None:
    world = map_to_world(read_ros_map(_write(tmp_path, _two_rooms(1.6), resolution=0.05)))
    assert len(world.rooms) == 1 and not world.doors


def test_auto_room_types_by_size() -> None:
    areas = [20.0, 12.0, 6.0, 11.0, 5.0, 9.0]
    widths = [3.0, 3.0, 2.0, 3.0, 2.0, 1.2]
    assert auto_room_types(areas, widths) == ["living room", "kitchen", "bathroom", "bedroom", "bathroom", "hallway"]


# -- the shipped example ----------------------------------------------------------------------------
def test_the_example_flat_splits_into_its_five_rooms() -> None:
    ros_map = read_ros_map(MAPS / "flat.yaml")
    world = map_to_world(ros_map)
    validate_world(world)
    assert len(world.rooms) == 5 and len(world.doors) == 5
    assert sorted(round(d.width_m, 2) for d in world.doors) == [0.8, 0.8, 0.9, 0.9, 0.9]
    assert world.metadata.name == "flat" and "flat.yaml" in world.metadata.notes
    inside = np.zeros(ros_map.grid.spec.shape, bool)
    inside[10:-10, 10:-10] = True
    stray = ros_map.free & ~inside  # the free specks outside the flat: not part of it
    assert stray.any() and (structure_mask(world, ros_map.grid.spec) == (~ros_map.free | stray)).all()
    truth = ground_truth_grid(world)  # on its own grid, offset from the map's: the same cells up to rasterisation
    rows, cols = np.mgrid[0:truth.spec.height_cells, 0:truth.spec.width_cells]
    r, c = ros_map.grid.spec.world_to_cell(*truth.spec.cell_to_world(rows, cols))
    on_map = ros_map.grid.spec.contains_cell(r, c)
    map_floor = np.zeros(truth.spec.shape, bool)
    map_floor[on_map] = (ros_map.free & inside)[r[on_map], c[on_map]]
    assert float(np.mean(truth.free() == map_floor)) > 0.97


def test_labelled_rooms_keep_their_ids_and_types() -> None:
    labels = read_rooms_file(MAPS / "flat_rooms.yaml")
    flat = read_ros_map(MAPS / "flat.yaml")
    world = map_to_world(flat, labels)
    validate_world(world)
    assert [(r.room_id, r.room_type) for r in world.rooms] == [(lab.room_id, lab.room_type) for lab in labels]
    assert len(world.doors) == 5
    overlapping = [*labels, RoomLabel("hallway", ((0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)))]
    with pytest.raises(RosMapError, match=r"rooms\[5\].polygon overlaps rooms\[0\]"):
        map_to_world(flat, overlapping)
    with pytest.raises(RosMapError, match=r"rooms\[0\].polygon: needs at least 4 corners"):
        map_to_world(flat, [RoomLabel("kitchen", ((0.0, 0.0), (2.0, 0.0), (2.0, 2.0)))])
    with pytest.raises(RosMapError, match="covers no free cell"):
        map_to_world(flat, [RoomLabel("kitchen", ((20.0, 20.0), (21.0, 20.0), (21.0, 21.0), (20.0, 21.0)))])


@pytest.mark.parametrize(("kind", "text", "message"), [
    ("rooms", "- {type: ballroom, polygon: [[0, 0], [1, 0], [1, 1], [0, 1]]}", r"rooms\[0\].type"),
    ("rooms", "- {type: kitchen}", r"rooms\[0\]: missing key\(s\) polygon"),
    ("rooms", "- {type: kitchen, polygon: [[0, 0], [1, 0]]}", r"rooms\[0\].polygon must be"),
    ("rooms", "- {type: kitchen, polygon: [[0, 0], [1, 0], [1, .nan], [0, 1]]}", "finite number"),
    ("rooms", "{type: kitchen}", "YAML list"),
    ("rooms", "[]", "lists no rooms"),
    ("objects", "- {category: sofa, x: 1, y: 2, colour: red}", r"objects\[0\]: unknown key\(s\) colour"),
    ("objects", "- {category: sofa, x: 1, y: 2, size: [1, 0, 1]}", "every extent must be positive"),
    ("objects", "- {category: sofa, x: one, y: 2}", r"objects\[0\].x must be a finite number"),
])
def test_bad_rooms_and_objects_files(tmp_path: Path, kind: str, text: str, message: str) -> None:
    path = tmp_path / f"{kind}.yaml"
    path.write_text(text)
    with pytest.raises(RosMapError, match=message):
        (read_rooms_file if kind == "rooms" else read_objects_file)(path)


# -- furnishing and user objects --------------------------------------------------------------------
def test_furnish_modes_and_user_objects(tmp_path: Path) -> None:
    semantic = import_ros_map(MAPS / "flat.yaml", furnish="semantic", seed=1)
    assert len(semantic.objects) > 15 and semantic.metadata.layout == "semantic" and semantic.metadata.seed == 1
    assert import_ros_map(MAPS / "flat.yaml", furnish="semantic", seed=1) == semantic  # deterministic
    shuffled = import_ros_map(MAPS / "flat.yaml", furnish="shuffled", seed=1)
    assert sorted(o.instance_id for o in shuffled.objects) == sorted(o.instance_id for o in semantic.objects)
    assert shuffled.metadata.layout == "shuffled"
    bare = import_ros_map(MAPS / "flat.yaml", furnish="none")
    assert not bare.objects and bare.metadata.layout == "preset"
    sofa = next(o for o in semantic.objects if o.category == "sofa")
    objects = tmp_path / "objects.yaml"
    objects.write_text(yaml.safe_dump([{"category": "backpack", "x": sofa.pose.x_m, "y": sofa.pose.y_m},
                                       {"category": "couch", "x": 2.0, "y": 5.5, "size": [1.6, 0.8, 0.8]}]))
    mine = import_ros_map(MAPS / "flat.yaml", objects_file=objects, furnish="semantic", seed=1)
    added = mine.objects[-2:]
    assert [o.category for o in added] == ["backpack", "sofa"] and added[1].size_m == (1.6, 0.8, 0.8)
    assert sofa.instance_id not in {o.instance_id for o in mine.objects}  # the sofa under the backpack: left out
    assert all(o.support_id != sofa.instance_id for o in mine.objects)
    catalog = primitive_catalog()
    with pytest.raises(RosMapError, match="outside every room"):
        place_user_objects(bare, [ObjectLabel("chair", 50.0, 50.0)], catalog)
    with pytest.raises(RosMapError, match="unknown object category"):
        place_user_objects(bare, [ObjectLabel("spaceship", 1.0, 1.0)], catalog)
    with pytest.raises(RosMapError, match=r"objects\[1\] \(chair\) overlaps objects\[0\]"):
        place_user_objects(bare, [ObjectLabel("chair", 1.0, 1.0), ObjectLabel("chair", 1.1, 1.0)], catalog)


def test_cli_imports_a_map(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out, png = tmp_path / "flat.json", tmp_path / "flat.png"
    assert main(["world", "--from-ros-map", str(MAPS / "flat.yaml"), "--furnish", "none", "--assets", "primitive",
                 "--out", str(out), "--png", str(png)]) == 0
    assert len(load_world(out).rooms) == 5 and png.stat().st_size > 10_000
    assert "flat: 5 rooms" in capsys.readouterr().out
    assert main(["world", "--from-ros-map", str(MAPS / "flat.yaml"), "--rooms-file", str(MAPS / "flat_rooms.yaml"),
                 "--furnish", "none", "--assets", "primitive", "--out", str(out)]) == 0
    assert {r.room_id for r in load_world(out).rooms} == {"living_room", "kitchen", "bedroom", "bathroom", "study"}
    assert main(["world", "--from-ros-map", str(tmp_path / "none.yaml")]) == 2
    assert "cannot read map file" in capsys.readouterr().err
    assert main(["world", "--seed", "1", "--furnish", "none"]) == 2
    assert "only with --from-ros-map" in capsys.readouterr().err


# -- export and the round trip through generated houses ---------------------------------------------
def test_export_writes_map_server_values(tmp_path: Path) -> None:
    world = generate_world(1)
    image, meta = world_to_ros_map(world)
    assert set(np.unique(image).tolist()) == {0, 205, 254}
    assert meta["origin"][2] == 0.0 and meta["mode"] == "trinary" and meta["negate"] == 0
    pgm = save_ros_map(world, tmp_path / "house.yaml")
    assert pgm.read_bytes()[:2] == b"P5" and yaml.safe_load((tmp_path / "house.yaml").read_text())["image"] == pgm.name
    back = read_ros_map(tmp_path / "house.yaml")
    assert (back.grid.data[::-1] == np.where(image == 0, 100, np.where(image == 254, 0, -1))).all()


ROBOT_RADIUS_M = 0.18  # the TurtleBot's body
ROUND_TRIP_SEEDS = range(8)


def _iou(a: np.ndarray, b: np.ndarray) -> float:
    return float((a & b).sum() / max((a | b).sum(), 1))


def _reachable(world: World, spec: GridSpec) -> np.ndarray:
    """Cells a disc of the robot's radius reaches: the largest free piece after inflating the structure."""
    free = ~inflate(structure_mask(world, spec), ROBOT_RADIUS_M / spec.resolution_m)
    labels, _ = ndimage.label(free)
    sizes = np.bincount(labels.ravel())
    sizes[0] = 0
    return np.asarray(labels == sizes.argmax())


def _agreement(original: World, imported: World, map_spec: GridSpec) -> dict[str, float]:
    x0, y0, x1, y1 = original.bounds  # a finer grid, offset from the map's, measures the geometry itself
    fine = GridSpec.from_bounds(x0 - 0.293, y0 - 0.289, x1 + 0.3, y1 + 0.3, 0.02)
    rooms = [max(_iou(room_mask(r, fine), room_mask(q, fine)) for q in imported.rooms) for r in original.rooms]
    gaps = [min((math.dist((d.center_x_m, d.center_y_m), (e.center_x_m, e.center_y_m)) for e in imported.doors),
                default=math.inf) for d in original.doors]
    reach_o, reach_i = _reachable(original, fine), _reachable(imported, fine)
    return {"walls_map_grid": _iou(structure_mask(original, map_spec), structure_mask(imported, map_spec)),
            "walls_fine": _iou(structure_mask(original, fine), structure_mask(imported, fine)),
            "floor_fine": _iou(~structure_mask(original, fine), ~structure_mask(imported, fine)),
            "rooms_mean_iou": float(np.mean(rooms)), "rooms_min_iou": float(min(rooms)),
            "rooms_extra": float(len(imported.rooms) - len(original.rooms)),
            "doors_within_0.5m": float(np.mean([g <= 0.5 for g in gaps])) if gaps else 1.0,
            "reach_iou": _iou(reach_o, reach_i), "reach_ratio": float(reach_i.sum() / reach_o.sum())}


@pytest.fixture(scope="module")
def round_trips(tmp_path_factory: pytest.TempPathFactory) -> dict[int, dict[str, float]]:
    folder = tmp_path_factory.mktemp("round_trip")
    out = {}
    for seed in ROUND_TRIP_SEEDS:
        original = generate_world(seed)
        save_ros_map(original, folder / f"house{seed}.yaml")
        ros_map = read_ros_map(folder / f"house{seed}.yaml")
        imported = map_to_world(ros_map)
        validate_world(imported)
        floor = largest_component(usable_floor(ros_map.free, 0.15 / 0.05))  # the free space it keeps
        assert (structure_mask(imported, ros_map.grid.spec) == ~floor).all()
        out[seed] = _agreement(original, imported, ros_map.grid.spec)
    return out


def test_round_trip_through_generated_houses(round_trips: dict[int, dict[str, float]]) -> None:
    keys = list(next(iter(round_trips.values())))
    print("\nROS map round trip (generate_world(seed) -> save_ros_map at 0.05 m -> map_to_world):")
    print("seed " + " ".join(f"{k:>17}" for k in keys))
    for seed, row in round_trips.items():
        print(f"{seed:>4} " + " ".join(f"{row[k]:>17.3f}" for k in keys))
    mean = {k: float(np.mean([row[k] for row in round_trips.values()])) for k in keys}
    print("mean " + " ".join(f"{mean[k]:>17.3f}" for k in keys))
    for row in round_trips.values():
        assert row["walls_map_grid"] == 1.0  # on the map's own grid the import reproduces the map exactly
        assert row["walls_fine"] > 0.93 and row["floor_fine"] > 0.97
        assert row["rooms_extra"] == 0 and row["rooms_min_iou"] > 0.85 and row["doors_within_0.5m"] == 1.0
        assert row["reach_iou"] > 0.95 and 0.95 < row["reach_ratio"] < 1.05
