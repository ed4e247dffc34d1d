"""Ground-truth 2D occupancy of a World, and reachability by a round robot. Pure numpy/cv2."""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from matplotlib.path import Path
from numpy.typing import NDArray
from scipy import ndimage

from finder.errors import ConfigError
from finder.mapping.grid import FREE, OCCUPIED, GridSpec, OccupancyGrid
from finder.types import Pose2D
from worlds.geometry2d import Corners, rect_corners, wall_corners
from worlds.limits import MAX_GRID_CELLS, WorldFileError
from worlds.model import Door, PlacedObject, Room, Wall, World

BoolGrid = NDArray[np.bool_]


@dataclass(frozen=True)
class BlockingBand:
    """Objects whose vertical extent meets [low, high] block a ground robot."""

    low_m: float = 0.02
    high_m: float = 0.45

    def blocks(self, obj: PlacedObject) -> bool:
        return obj.pose.z_m < self.high_m and obj.top_z_m > self.low_m


FILL_CHUNK_CELLS = 1_000_000  # _fill tests at most this many cell centres at once (memory stays bounded)


def world_grid_spec(world: World, resolution_m: float = 0.05, pad_m: float = 0.3) -> GridSpec:
    """The grid covering the world's bounds plus ``pad_m``; refused (not allocated later) beyond
    ``MAX_GRID_CELLS`` cells or for bounds that are not finite (a World built in code, unvalidated)."""
    if not (isinstance(resolution_m, int | float) and math.isfinite(resolution_m) and resolution_m > 0.0):
        raise ConfigError(f"resolution_m must be a positive finite number, got {resolution_m!r}")
    if not (isinstance(pad_m, int | float) and math.isfinite(pad_m) and pad_m >= 0.0):
        raise ConfigError(f"pad_m must be a finite number >= 0, got {pad_m!r}")
    x0, y0, x1, y1 = (v + d for v, d in zip(world.bounds, (-pad_m, -pad_m, pad_m, pad_m), strict=True))
    span_x, span_y = x1 - x0, y1 - y0
    if not (math.isfinite(span_x) and math.isfinite(span_y)):
        raise WorldFileError(f"the world's bounds ({x0}, {y0}) - ({x1}, {y1}) are not finite: validate the world")
    cells = math.ceil(span_x / resolution_m) * math.ceil(span_y / resolution_m)
    if cells > MAX_GRID_CELLS:
        raise WorldFileError(f"the world spans {span_x:.1f} m x {span_y:.1f} m: its grid at {resolution_m} m would "
                             f"hold {cells} cells, more than {MAX_GRID_CELLS}; use a coarser resolution")
    return GridSpec.from_bounds(x0, y0, x1, y1, resolution_m)


def _fill(mask: NDArray[np.uint8], spec: GridSpec, corners: Corners) -> None:
    """Set the cells whose centre lies inside the polygon ``corners`` (world metres)."""
    lo_r, lo_c = spec.world_to_cell(float(corners[:, 0].min()), float(corners[:, 1].min()))
    hi_r, hi_c = spec.world_to_cell(float(corners[:, 0].max()), float(corners[:, 1].max()))
    r0, c0 = max(int(lo_r), 0), max(int(lo_c), 0)
    r1, c1 = min(int(hi_r), spec.height_cells - 1), min(int(hi_c), spec.width_cells - 1)
    if r1 < r0 or c1 < c0:
        return
    path = Path(corners)
    step = max(1, FILL_CHUNK_CELLS // (c1 - c0 + 1))
    for ra in range(r0, r1 + 1, step):
        rb = min(ra + step, r1 + 1)
        rows, cols = np.mgrid[ra:rb, c0 : c1 + 1]
        xs, ys = spec.cell_to_world(rows.ravel(), cols.ravel())
        inside = path.contains_points(np.stack([xs, ys], axis=1), radius=1e-9)
        mask[ra:rb, c0 : c1 + 1] |= inside.reshape(rows.shape).astype(np.uint8)


def room_mask(room: Room, spec: GridSpec) -> BoolGrid:
    mask = np.zeros(spec.shape, np.uint8)
    _fill(mask, spec, np.asarray(room.polygon, dtype=np.float64))
    return mask.astype(bool)


def door_gap_corners(door: Door, wall: Wall) -> Corners:
    """The opening a door cuts, a little thicker than its wall."""
    return rect_corners(door.center_x_m, door.center_y_m, door.width_m, wall.thickness_m + 0.02, wall.yaw_rad)


def structure_mask(world: World, spec: GridSpec) -> BoolGrid:
    """Occupied by structure: outside every room, or under a wall (door openings cut out)."""
    inside = np.zeros(spec.shape, np.uint8)
    for room in world.rooms:
        _fill(inside, spec, np.asarray(room.polygon, dtype=np.float64))
    walls = np.zeros(spec.shape, np.uint8)
    for wall in world.walls:
        _fill(walls, spec, wall_corners(wall))
    gaps = np.zeros(spec.shape, np.uint8)
    by_id = {w.wall_id: w for w in world.walls}
    for door in world.doors:
        _fill(gaps, spec, door_gap_corners(door, by_id[door.wall_id]))
    return np.asarray(((inside == 0) | (walls == 1)) & (gaps == 0))


def object_footprint(obj: PlacedObject) -> Corners:
    return rect_corners(obj.pose.x_m, obj.pose.y_m, obj.size_m[0], obj.size_m[1], obj.pose.yaw_rad)


def objects_mask(objects: Iterable[PlacedObject], spec: GridSpec, band: BlockingBand | None = None) -> BoolGrid:
    band = band or BlockingBand()
    mask = np.zeros(spec.shape, np.uint8)
    for obj in objects:
        if band.blocks(obj):
            _fill(mask, spec, object_footprint(obj))
    return mask.astype(bool)


def ground_truth_grid(world: World, resolution_m: float = 0.05, band: BlockingBand | None = None) -> OccupancyGrid:
    """Walls, outside and robot-blocking objects at 100, the rest free (0); no unknown cells."""
    spec = world_grid_spec(world, resolution_m)
    occupied = structure_mask(world, spec) | objects_mask(world.objects, spec, band)
    data = np.where(occupied, OCCUPIED, FREE).astype(np.int8)
    return OccupancyGrid(spec, data)


def inflate(occupied: BoolGrid, radius_cells: float) -> BoolGrid:
    """Cells closer than ``radius_cells`` (centre to centre) to an occupied cell."""
    distance = ndimage.distance_transform_edt(~occupied)
    return np.asarray(distance <= radius_cells)


class ReachabilityChecker:
    """Which rooms a disc robot reaches, for a fixed structure and changing objects."""

    def __init__(self, world: World, spec: GridSpec, radius_m: float, band: BlockingBand | None = None) -> None:
        self.spec = spec
        self.radius_cells = radius_m / spec.resolution_m
        self.band = band or BlockingBand()
        self.structure = structure_mask(world, spec)
        self.room_masks = {r.room_id: room_mask(r, spec) for r in world.rooms}
        self.start_room = world.rooms[0].room_id

    def reachable(self, objects: Iterable[PlacedObject]) -> dict[str, bool]:
        occupied = self.structure | objects_mask(objects, self.spec, self.band)
        free = ~inflate(occupied, self.radius_cells)
        labels, _ = ndimage.label(free)
        start_labels = labels[self.room_masks[self.start_room] & free]
        if start_labels.size == 0:
            return {rid: False for rid in self.room_masks}
        main = int(np.bincount(start_labels).argmax())
        return {rid: bool(np.any(labels[m] == main)) for rid, m in self.room_masks.items()}

    def all_reachable(self, objects: Iterable[PlacedObject]) -> bool:
        return all(self.reachable(objects).values())


def reachable_rooms(world: World, radius_m: float, resolution_m: float = 0.05) -> dict[str, bool]:
    """Rooms of ``world`` reachable by a disc of ``radius_m`` on its ground-truth grid."""
    spec = world_grid_spec(world, resolution_m)
    return ReachabilityChecker(world, spec, radius_m).reachable(world.objects)


def random_free_poses(world: World, n: int, rng: np.random.Generator) -> list[Pose2D]:
    """``n`` poses at the centres of random free cells of the ground-truth grid, random headings."""
    truth = ground_truth_grid(world)
    rows, cols = np.nonzero(truth.data == FREE)
    poses = []
    for k in rng.integers(rows.size, size=n):
        x, y = truth.spec.cell_to_world(rows[k], cols[k])
        poses.append(Pose2D(float(x), float(y), float(rng.uniform(-math.pi, math.pi))))
    return poses
