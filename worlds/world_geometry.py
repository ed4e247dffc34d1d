"""The geometric checks of :func:`worlds.validation.validate_world`, fast enough for the largest world
:mod:`worlds.limits` allows (20000 walls, 5000 objects, 2000-vertex rooms).

Each pairwise test first compares axis-aligned bounding boxes with numpy, one row against all the
others, and runs the exact (separating-axis) test on the few pairs left.
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Iterator

import numpy as np
from numpy.typing import NDArray

from worlds.geometry2d import overlap_depth, point_in_polygon
from worlds.limits import WALL_OVERLAP_TOLERANCE_M, WorldFileError
from worlds.model import Door, PlacedObject, Point, World
from worlds.occupancy import object_footprint
from worlds.placement import collides
from worlds.walls import WallBox, wall_boxes

AXIS_EPS_M = 1e-6  # an edge along x or y within this (as worlds.walls reads them)
TOUCH_M = 1e-9  # non-adjacent polygon edges closer than this touch


def check_simple_rectilinear(polygon: tuple[Point, ...], field: str) -> None:
    """Every edge runs along x or y, no edge has zero length, and no two edges meet except adjacent
    ones at their shared vertex (so the polygon neither crosses nor touches itself)."""
    n = len(polygon)
    boxes = []
    for k in range(n):
        (x0, y0), (x1, y1) = polygon[k], polygon[(k + 1) % n]
        dx, dy = abs(x1 - x0), abs(y1 - y0)
        if dx <= AXIS_EPS_M and dy <= AXIS_EPS_M:
            raise WorldFileError(f"{field}[{k}]: the edge to the next vertex has zero length (a repeated vertex)")
        if dx > AXIS_EPS_M and dy > AXIS_EPS_M:
            raise WorldFileError(f"{field}[{k}]: the edge to the next vertex is not along x or y "
                                 f"(rooms are axis-aligned polygons)")
        boxes.append((min(x0, x1), max(x0, x1), min(y0, y1), max(y0, y1)))
    # An axis-aligned segment is its own bounding box: two of them meet iff their boxes do.
    for a, b in _meeting_pairs(boxes):
        ox = min(boxes[a][1], boxes[b][1]) - max(boxes[a][0], boxes[b][0])
        oy = min(boxes[a][3], boxes[b][3]) - max(boxes[a][2], boxes[b][2])
        adjacent = (b - a) % n in (1, n - 1)
        if adjacent and ox <= 2 * AXIS_EPS_M and oy <= 2 * AXIS_EPS_M:
            continue  # neighbours meet at their shared vertex only
        first, second = min(a, b), max(a, b)
        raise WorldFileError(f"{field}: the edges from vertex {first} and from vertex {second} "
                             f"{'fold back over each other' if adjacent else 'meet'}: "
                             f"a room polygon must not cross or touch itself")


SWEEP_NUMPY_ABOVE = 64  # edges: beyond this the sweep compares each edge with the rest in numpy


def _meeting_pairs(boxes: list[tuple[float, float, float, float]]) -> Iterator[tuple[int, int]]:
    """Pairs of (x0, x1, y0, y1) boxes that meet (within ``TOUCH_M``): a sweep in x."""
    order = sorted(range(len(boxes)), key=lambda k: boxes[k][0])
    if len(boxes) <= SWEEP_NUMPY_ABOVE:
        for pos, a in enumerate(order):
            alx, ahx, aly, ahy = boxes[a]
            for b in order[pos + 1 :]:
                blx, bhx, bly, bhy = boxes[b]
                if blx > ahx + TOUCH_M:
                    break
                if min(ahx, bhx) - max(alx, blx) >= -TOUCH_M and min(ahy, bhy) - max(aly, bly) >= -TOUCH_M:
                    yield a, b
        return
    sorted_boxes = np.asarray(boxes, dtype=np.float64)[order]
    lx, hx, ly, hy = sorted_boxes.T
    ends = np.searchsorted(lx, hx + TOUCH_M, side="right")
    for pos in range(len(boxes)):
        rest = slice(pos + 1, int(ends[pos]))
        meet = ((np.minimum(hx[pos], hx[rest]) - np.maximum(lx[pos], lx[rest]) >= -TOUCH_M)
                & (np.minimum(hy[pos], hy[rest]) - np.maximum(ly[pos], ly[rest]) >= -TOUCH_M))
        for k in np.nonzero(meet)[0]:
            yield order[pos], order[pos + 1 + int(k)]


def rooms_containing(world: World) -> list[list[str]]:
    """Per object, the rooms whose polygon holds its centre (boundary included, as
    :func:`worlds.geometry2d.point_in_polygon`)."""
    if not world.objects:
        return []
    bounds = np.array([r.bounds for r in world.rooms], dtype=np.float64) + np.array([-1e-6, -1e-6, 1e-6, 1e-6])
    out = []
    for obj in world.objects:
        x, y = obj.pose.x_m, obj.pose.y_m
        near = np.nonzero((bounds[:, 0] <= x) & (x <= bounds[:, 2]) & (bounds[:, 1] <= y) & (y <= bounds[:, 3]))[0]
        out.append([world.rooms[k].room_id for k in near if point_in_polygon(x, y, world.rooms[k].polygon)])
    return out


def _footprint_boxes(objects: tuple[PlacedObject, ...]) -> NDArray[np.float64]:
    """Per object: centre x, y, half extents in x, y of its footprint's bounding box, base z, top z."""
    a = np.array([(o.pose.x_m, o.pose.y_m, o.size_m[0] / 2, o.size_m[1] / 2, o.pose.yaw_rad, o.pose.z_m,
                   o.top_z_m) for o in objects], dtype=np.float64).reshape(-1, 7)
    c, s = np.abs(np.cos(a[:, 4])), np.abs(np.sin(a[:, 4]))
    hx = c * a[:, 2] + s * a[:, 3]
    hy = s * a[:, 2] + c * a[:, 3]
    return np.stack([a[:, 0], a[:, 1], hx, hy, a[:, 5], a[:, 6]], axis=1)


def check_objects_apart(objects: tuple[PlacedObject, ...]) -> None:
    """No two objects overlap in 3D (:func:`worlds.placement.collides`), except an object and what it
    stands on."""
    boxes = _footprint_boxes(objects)
    slack = 1e-6
    for i, obj in enumerate(objects):
        rest = boxes[i + 1 :]
        near = ((np.abs(rest[:, 0] - boxes[i, 0]) < rest[:, 2] + boxes[i, 2] + slack)
                & (np.abs(rest[:, 1] - boxes[i, 1]) < rest[:, 3] + boxes[i, 3] + slack)
                & (np.minimum(rest[:, 5], boxes[i, 5]) - np.maximum(rest[:, 4], boxes[i, 4]) > 0.0))
        for k in np.nonzero(near)[0]:
            j = i + 1 + int(k)
            other = objects[j]
            if collides(obj, [other], ignore=obj.support_id) and other.support_id != obj.instance_id:
                raise WorldFileError(f"objects[{i}] ({obj.instance_id!r}) overlaps objects[{j}] "
                                     f"({other.instance_id!r})")


def _solid_boxes(world: World) -> tuple[list[tuple[str, WallBox]], NDArray[np.float64]]:
    """The walls' solid boxes (door openings cut out) and, per box, centre, half extents, z range."""
    doors: dict[str, list[Door]] = defaultdict(list)
    for door in world.doors:
        doors[door.wall_id].append(door)
    boxes = [(w.wall_id, box) for w in world.walls for box in wall_boxes(w, doors[w.wall_id])]
    rows = []
    for _, b in boxes:
        c, s = abs(math.cos(b.yaw_rad)), abs(math.sin(b.yaw_rad))
        rows.append((b.center_x_m, b.center_y_m, c * b.length_m / 2 + s * b.thickness_m / 2,
                     s * b.length_m / 2 + c * b.thickness_m / 2, b.z0_m, b.z1_m))
    return boxes, np.array(rows, dtype=np.float64).reshape(-1, 6)


def check_objects_clear_of_walls(world: World) -> None:
    """No object's box enters a solid wall box by more than ``WALL_OVERLAP_TOLERANCE_M`` (in plan and in
    height: an object may stand in a doorway, under the lintel)."""
    if not world.objects or not world.walls:
        return
    walls, solid = _solid_boxes(world)
    objects = _footprint_boxes(world.objects)
    tol = WALL_OVERLAP_TOLERANCE_M
    for i, obj in enumerate(world.objects):
        o = objects[i]
        near = np.nonzero((np.abs(solid[:, 0] - o[0]) < solid[:, 2] + o[2])
                          & (np.abs(solid[:, 1] - o[1]) < solid[:, 3] + o[3])
                          & (np.minimum(solid[:, 5], o[5]) - np.maximum(solid[:, 4], o[4]) > tol))[0]
        if near.size == 0:
            continue
        footprint = object_footprint(obj)
        for k in near:
            wall_id, box = walls[int(k)]
            depth = overlap_depth(footprint, box.corners())
            if depth > tol:
                raise WorldFileError(f"objects[{i}].pose: the footprint of {obj.instance_id!r} enters wall "
                                     f"{wall_id!r} by {depth:.3f} m (at most {tol} m)")
