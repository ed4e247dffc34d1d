"""A ROS map as a World skeleton: rooms, walls and doors (no objects). Pure numpy/scipy.

* Floor = the cells map_server publishes as 0 (free), less free space narrower than ``min_gap_m``
  (pinholes in walls, one-cell bumps: ``usable_floor``); occupied, unknown and intermediate cells
  are solid, so the robot never wanders into unknown space. Only the largest 4-connected piece of
  floor is kept when the rooms are segmented automatically.
* Rooms: the user's labelled polygons (``RoomLabel``: a cell belongs to the polygon holding its
  centre, so the polygons snap to the map's cells), or ``worlds.rosmap.rooms``'s segmentation with
  room types by size (``auto_room_types``). Either way each room is a set of cells, and its
  polygon is that set's outline along cell edges: simple, counter-clockwise, rectilinear.
* Walls: the solid cells within ``wall_band_m`` (chessboard distance) of a room, or enclosed by
  those (a shaft between rooms), including solid cells a room claimed (a pillar), merged into few
  rectangles, each a Wall along its long side with the short side as thickness. So
  ``structure_mask`` on the map's own grid is exactly "not floor".
* Doors: each straight run where two rooms meet across floor cells becomes a wall spanning the
  run exactly (as thick as the jambs allow) with a door over its full length: a doorway with a
  lintel at ``door_height_m`` when solid cells close both ends and it is at most
  ``max_door_width_m`` wide, else an open boundary (door as high as the wall, so no lintel).

The map frame is the world frame (after a quarter-turn origin yaw, see ``worlds.rosmap.map_file``). Walls
and outlines follow the cells: a diagonal or curved wall becomes a staircase of small rectangles.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from reprlib import repr as quote  # bounded: a message quotes what it refuses

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from finder.errors import ConfigError
from finder.mapping.grid import GridSpec
from worlds.model import ROOM_TYPES, WALL_HEIGHT_M, Door, Point, Room, Wall, World, WorldMetadata
from worlds.occupancy import room_mask
from worlds.rosmap.cells import Corner, Passage, cover_rectangles, find_passages
from worlds.rosmap.map_file import RosMap, RosMapError
from worlds.rosmap.rooms import SegmentConfig, largest_component, segment_free_space, settle_region, smooth_regions

GENERATOR_VERSION = "ros-map-1"
# Types of the rooms after the living room, hallways and bathrooms, by decreasing area; then bedrooms.
TYPES_BY_SIZE = ("kitchen", "bedroom", "study", "bedroom", "dining room", "lounge")
HALLWAY_MAX_WIDTH_M = 1.6  # a room whose widest inscribed disc is narrower is a hallway
BATHROOM_MAX_AREA_M2 = 8.0
# A square of solid cells becomes a wall 2 mm long (walls need a length of at least 1 mm): its ends
# reach 1 mm past the square, far from any neighbouring cell centre.
SQUARE_HALF_LENGTH_M = 1e-3


@dataclass(frozen=True)
class ImportConfig:
    segment: SegmentConfig = field(default_factory=SegmentConfig)
    smooth_m: float = 0.4  # the largest square that may close a room's notches
    max_room_vertices: int = 48  # closing grows until a room's outline has at most this many corners
    wall_band_m: float = 0.25  # walls cover the solid cells this close to a room
    min_gap_m: float = 0.15  # free space narrower than this (pinholes, 1-2 cell bumps) counts as solid
    max_speck_m2: float = 0.1  # solid islands up to this area (specks, pillars) do not split rooms
    wall_height_m: float = WALL_HEIGHT_M
    door_height_m: float = 2.05

    def __post_init__(self) -> None:
        for name in ("smooth_m", "wall_band_m", "min_gap_m", "max_speck_m2", "wall_height_m", "door_height_m"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ConfigError(f"{name} must be a finite number >= 0, got {value}")
        if self.max_room_vertices < 4:
            raise ConfigError(f"max_room_vertices must be at least 4, got {self.max_room_vertices}")
        if not 0.0 < self.door_height_m <= self.wall_height_m:
            raise ConfigError(f"door_height_m must lie in (0, wall_height_m], got {self.door_height_m}")


@dataclass(frozen=True)
class RoomLabel:
    """A user's room: an axis-aligned polygon in map metres, a type from ``ROOM_TYPES``, an optional id."""

    room_type: str
    polygon: tuple[Point, ...]
    room_id: str | None = None


def auto_room_types(areas_m2: Sequence[float], widths_m: Sequence[float]) -> list[str]:
    """Room types by size, deterministic: the largest room is the living room; a room narrower than
    ``HALLWAY_MAX_WIDTH_M`` is a hallway; the (at most two) smallest rooms under
    ``BATHROOM_MAX_AREA_M2`` are bathrooms; the others, by decreasing area, take ``TYPES_BY_SIZE``,
    then bedrooms. Ties keep the input order."""
    order = sorted(range(len(areas_m2)), key=lambda i: (-areas_m2[i], i))
    types = ["bedroom"] * len(areas_m2)
    if not order:
        return types
    types[order[0]] = "living room"
    rest = [i for i in order[1:] if widths_m[i] >= HALLWAY_MAX_WIDTH_M]
    for i in order[1:]:
        if i not in rest:
            types[i] = "hallway"
    baths = [i for i in reversed(rest) if areas_m2[i] < BATHROOM_MAX_AREA_M2][:2]
    for i in baths:
        types[i] = "bathroom"
    for rank, i in enumerate(i for i in rest if i not in baths):
        types[i] = TYPES_BY_SIZE[rank] if rank < len(TYPES_BY_SIZE) else "bedroom"
    return types


def map_to_world(ros_map: RosMap, rooms: Sequence[RoomLabel] | None = None, config: ImportConfig | None = None,
                 name: str = "") -> World:
    """The World skeleton of ``ros_map`` (see the module docstring); rooms largest first."""
    cfg = config or ImportConfig()
    spec, res = ros_map.grid.spec, ros_map.grid.spec.resolution_m
    floor_all = usable_floor(ros_map.free, cfg.min_gap_m / res)
    if rooms is None:
        floor_all = largest_component(floor_all)
    if floor_all.sum() * res**2 < max(cfg.segment.min_room_area_m2, res**2):
        raise RosMapError(f"{ros_map.meta.image_path}: the map has no free space (no connected floor of at least "
                          f"{cfg.segment.min_room_area_m2} m²)")
    win, free = _window(spec, floor_all, math.ceil(cfg.wall_band_m / res) + 2)
    if rooms is None:
        labels = segment_free_space(fill_specks(free, cfg.max_speck_m2 / res**2), res, cfg.segment)
        owner, outlines = smooth_regions(labels, max(1, round(cfg.smooth_m / res)), cfg.max_room_vertices)
        floor = free & (owner >= 0)
        n = len(outlines)
        types = auto_room_types([float((owner == k).sum()) * res**2 for k in range(n)], _widths(floor, owner, n, res))
        given: list[str | None] = [None] * n
    else:
        owner, outlines = _labelled_regions(rooms, win, free)
        floor = free & (owner >= 0)
        types, given = [r.room_type for r in rooms], [r.room_id for r in rooms]
    order = list(range(len(outlines)))
    if rooms is None:  # largest first: the furnisher's walkway check starts from rooms[0]
        order.sort(key=lambda k: -int((owner == k).sum()))
    ids = dict(zip(order, _ids([types[k] for k in order], [given[k] for k in order]), strict=True))
    world_rooms = tuple(Room(ids[k], types[k], tuple(_point(win, c) for c in outlines[k])) for k in order)
    walls = _solid_walls(~floor & _near(owner >= 0, cfg.wall_band_m / res), win, cfg.wall_height_m)
    door_walls, doors = _doors(find_passages(owner, floor), win, ids, cfg)
    source = ros_map.meta.yaml_path
    meta = WorldMetadata(None, GENERATOR_VERSION, "semantic", name or source.stem,
                         f"imported from ROS map {source.name} ({ros_map.meta.image_path.name}, "
                         f"{res} m/cell, mode {ros_map.meta.mode})")
    return World(world_rooms, walls + door_walls, doors, (), meta)


def usable_floor(free: NDArray[np.bool_], min_gap_cells: float) -> NDArray[np.bool_]:
    """``free`` opened by a square of ``min_gap_cells`` (rounded; none below 2): free space narrower
    than that, which no robot uses, becomes solid. Rectangles and wider passages stay as they are."""
    side = round(min_gap_cells)
    if side < 2:
        return free
    opened = ndimage.binary_opening(np.pad(free, side), np.ones((side, side), bool))[side:-side, side:-side]
    return np.asarray(opened & free)


def fill_specks(free: NDArray[np.bool_], max_cells: float) -> NDArray[np.bool_]:
    """``free`` with its solid islands of at most ``max_cells`` cells filled (for the room split only)."""
    islands, n = ndimage.label(ndimage.binary_fill_holes(free) & ~free)
    if n == 0:
        return free
    small = np.flatnonzero(np.bincount(islands.ravel()) <= max_cells)
    return np.asarray(free | np.isin(islands, small[small > 0]))


def _window(spec: GridSpec, mask: NDArray[np.bool_], pad: int) -> tuple[GridSpec, NDArray[np.bool_]]:
    """The bounding box of ``mask`` grown by ``pad`` cells (beyond the map: not free)."""
    rows, cols = np.nonzero(mask)
    r0, c0 = int(rows.min()) - pad, int(cols.min()) - pad
    r1, c1 = int(rows.max()) + pad + 1, int(cols.max()) + pad + 1
    out = np.zeros((r1 - r0, c1 - c0), bool)
    h, w = mask.shape
    out[max(r0, 0) - r0:min(r1, h) - r0, max(c0, 0) - c0:min(c1, w) - c0] = mask[max(r0, 0):r1, max(c0, 0):c1]
    return spec.subgrid(r0, c0, r1 - r0, c1 - c0), out


def _point(spec: GridSpec, corner: Corner) -> Point:
    return _round(spec.corner_to_world(*corner))


def _ids(types: list[str], given: list[str | None]) -> list[str]:
    taken = {g for g in given if g}
    counts: dict[str, int] = {}
    out = []
    for room_type, rid in zip(types, given, strict=True):
        while not rid:
            counts[room_type] = counts.get(room_type, 0) + 1
            candidate = f"{room_type.replace(' ', '_')}_{counts[room_type]}"
            rid = candidate if candidate not in taken else None
        taken.add(rid)
        out.append(rid)
    return out


def _widths(floor: NDArray[np.bool_], owner: NDArray[np.int32], n: int, res: float) -> list[float]:
    """Diameter of each room's largest inscribed disc (m), on the floor cells."""
    distance = ndimage.distance_transform_edt(np.pad(floor, 1))[1:-1, 1:-1]
    return [2.0 * float(distance[(owner == k) & floor].max(initial=0.0)) * res for k in range(n)]


def _near(mask: NDArray[np.bool_], cells: float) -> NDArray[np.bool_]:
    """Cells within ``cells`` of ``mask`` in the chessboard metric (square wall corners), and the
    cells they enclose (a shaft between rooms is solid all through)."""
    near = ndimage.distance_transform_cdt(~mask, metric="chessboard") <= cells
    return np.asarray(ndimage.binary_fill_holes(near))


def _labelled_regions(rooms: Sequence[RoomLabel], spec: GridSpec,
                      free: NDArray[np.bool_]) -> tuple[NDArray[np.int32], list[list[Corner]]]:
    """Cells (by centre) of each labelled polygon, checked, and their outlines."""
    owner = np.full(spec.shape, -1, np.int32)
    for i, label in enumerate(rooms):
        if label.room_type not in ROOM_TYPES:
            raise RosMapError(f"rooms[{i}].type: unknown room type {quote(label.room_type)} "
                              f"(known: {', '.join(ROOM_TYPES)})")
        pts = label.polygon
        if len(pts) < 4 or any(a[0] != b[0] and a[1] != b[1] for a, b in zip(pts, pts[1:] + pts[:1], strict=True)):
            raise RosMapError(f"rooms[{i}].polygon: needs at least 4 corners joined by axis-aligned edges")
        cells = room_mask(Room(f"rooms[{i}]", label.room_type, pts), spec)
        clash = owner[cells]
        if (clash >= 0).any():
            raise RosMapError(f"rooms[{i}].polygon overlaps rooms[{int(clash[clash >= 0][0])}]")
        if not (cells & free).any():
            raise RosMapError(f"rooms[{i}].polygon covers no free cell of the map")
        owner[cells] = i
    outlines = []
    for i in range(len(rooms)):
        own = owner == i
        try:
            region, outline = settle_region(own, own | (owner == -1), 1)
        except ValueError as error:
            raise RosMapError(f"rooms[{i}].polygon: on the map's cells {error}") from error
        owner[region] = i
        outlines.append(outline)
    return owner, outlines


def _solid_walls(mask: NDArray[np.bool_], spec: GridSpec, height_m: float) -> tuple[Wall, ...]:
    """One wall per rectangle of ``mask``: along its long side, as thick as its short side."""
    walls: list[Wall] = []
    for r0, c0, r1, c1 in cover_rectangles(mask):
        (x0, y0), (x1, y1) = spec.corner_to_world(r0, c0), spec.corner_to_world(r1, c1)
        xc, yc = (x0 + x1) / 2, (y0 + y1) / 2
        along_x = x1 - x0 >= y1 - y0
        thickness = y1 - y0 if along_x else x1 - x0
        half = max(abs((x1 - x0) - (y1 - y0)) / 2, SQUARE_HALF_LENGTH_M)
        start, end = ((xc - half, yc), (xc + half, yc)) if along_x else ((xc, yc - half), (xc, yc + half))
        walls.append(Wall(f"wall_{len(walls)}", _round(start), _round(end), round(thickness, 6), height_m))
    return tuple(walls)


def _round(p: tuple[float, float]) -> Point:
    return (round(p[0], 6), round(p[1], 6))


def _doors(passages: list[Passage], spec: GridSpec, ids: dict[int, str],
           cfg: ImportConfig) -> tuple[tuple[Wall, ...], tuple[Door, ...]]:
    res = spec.resolution_m
    walls, doors = [], []
    for i, p in enumerate(passages):
        if p.axis == "v":  # the line x = corner column ``line``, from corner row lo to hi
            start, end = spec.corner_to_world(p.lo, p.line), spec.corner_to_world(p.hi, p.line)
        else:
            start, end = spec.corner_to_world(p.line, p.lo), spec.corner_to_world(p.line, p.hi)
        width = round((p.hi - p.lo) * res, 6)
        a, b = ids[p.rooms[0]], ids[p.rooms[1]]
        thickness = round(2 * p.depth * res if p.depth else 0.8 * res, 6)
        wall = Wall(f"door_wall_{i}", _round(start), _round(end), thickness, cfg.wall_height_m, False, (a, b))
        doorway = p.bounded and width <= cfg.segment.max_door_width_m + 1e-9
        centre = _round(((start[0] + end[0]) / 2, (start[1] + end[1]) / 2))
        pair = (a, b) if a < b else (b, a)
        doors.append(Door(f"door_{i}", wall.wall_id, centre[0], centre[1], width, pair,
                          cfg.door_height_m if doorway else cfg.wall_height_m))
        walls.append(wall)
    return tuple(walls), tuple(doors)
