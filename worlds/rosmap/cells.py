"""Cell-level geometry for the ROS map import (pure numpy): region outlines, rectangle covers and
the straight passages where two regions meet.

Cells are indexed (row, col) with row 0 at min y (``GridSpec``); a grid *corner* (row, col) lies
at x = col, y = row in cell units, so the cell (r, c) spans corners (r, c) to (r + 1, c + 1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

BoolGrid = NDArray[np.bool_]
Corner = tuple[int, int]  # (row, col) of a grid corner
CellRect = tuple[int, int, int, int]  # row0, col0, row1, col1 (ends exclusive)

MAX_DOOR_DEPTH_CELLS = 8


def pinches(region: BoolGrid) -> NDArray[np.bool_]:
    """(H-1, W-1): 2x2 windows whose region cells touch only at a corner (the outline would touch itself)."""
    a, b, c, d = region[:-1, :-1], region[:-1, 1:], region[1:, :-1], region[1:, 1:]
    return np.asarray((a & d & ~b & ~c) | (b & c & ~a & ~d))


# Boundary edges of a cell (r, c) when its neighbour (dr, dc) lies outside, as corner offsets
# (start, end), directed so that the region lies on the left (counter-clockwise outlines).
_EDGES = (((-1, 0), (0, 0), (0, 1)), ((0, 1), (0, 1), (1, 1)), ((1, 0), (1, 1), (1, 0)), ((0, -1), (1, 0), (0, 0)))


def trace_outline(region: BoolGrid) -> list[Corner]:
    """The counter-clockwise outline of a 4-connected region along cell edges, collinear corners
    merged. ``ValueError`` when the region is empty, has holes, several pieces or a pinch."""
    padded = np.pad(region, 1)
    h, w = region.shape
    inside = padded[1:-1, 1:-1]
    following: dict[Corner, Corner] = {}
    for (dr, dc), (r0, c0), (r1, c1) in _EDGES:
        neighbour = padded[1 + dr:1 + dr + h, 1 + dc:1 + dc + w]
        rows, cols = np.nonzero(inside & ~neighbour)
        for r, c in zip(rows.tolist(), cols.tolist(), strict=True):
            start = (r + r0, c + c0)
            if start in following:
                raise ValueError("the region touches itself at a corner")
            following[start] = (r + r1, c + c1)
    if not following:
        raise ValueError("the region is empty")
    first = min(following)
    loop = [first]
    corner = following[first]
    while corner != first:
        loop.append(corner)
        corner = following[corner]
    if len(loop) != len(following):
        raise ValueError("the region has holes or several pieces")
    n = len(loop)

    def heading(a: Corner, b: Corner) -> tuple[int, int]:
        return (int(np.sign(b[0] - a[0])), int(np.sign(b[1] - a[1])))

    return [p for i, p in enumerate(loop) if heading(loop[i - 1], p) != heading(p, loop[(i + 1) % n])]


def cover_rectangles(mask: BoolGrid) -> list[CellRect]:
    """Few axis-aligned rectangles that tile ``mask`` exactly: from each uncovered cell in row-major
    order, the larger of (run right, then grow down) and (run down, then grow right)."""
    todo = mask.copy()
    h, w = todo.shape
    rects: list[CellRect] = []
    rows, cols = np.nonzero(todo)
    for r, c in zip(rows.tolist(), cols.tolist(), strict=True):
        if not todo[r, c]:
            continue
        c1 = c + _run(todo[r, c:])
        r1 = r + 1
        while r1 < h and todo[r1, c:c1].all():
            r1 += 1
        r2 = r + _run(todo[r:, c])
        c2 = c + 1
        while c2 < w and todo[r:r2, c2].all():
            c2 += 1
        rect = (r, c, r1, c1) if (r1 - r) * (c1 - c) >= (r2 - r) * (c2 - c) else (r, c, r2, c2)
        todo[rect[0]:rect[2], rect[1]:rect[3]] = False
        rects.append(rect)
    return rects


def _run(line: NDArray[np.bool_]) -> int:
    """Length of the leading run of True values."""
    stops = np.flatnonzero(~line)
    return int(stops[0]) if stops.size else int(line.size)


@dataclass(frozen=True)
class Passage:
    """Where two regions meet across free cells along a straight grid line.

    ``axis`` "v": the line x = ``line`` (between columns line - 1 and line), cells ``lo``..``hi`` - 1
    along y; "h": the line y = ``line``, cells along x. ``rooms`` = (label on the low side, label on
    the high side). ``bounded``: solid cells close both ends (a doorway, not an open boundary).
    ``depth``: the largest d such that a 2d-cell-thick wall through both ends lies on solid cells.
    """

    axis: str
    line: int
    lo: int
    hi: int
    rooms: tuple[int, int]
    bounded: bool
    depth: int


def find_passages(owner: NDArray[np.int32], floor: BoolGrid) -> list[Passage]:
    """Maximal runs of neighbouring floor cells of two different regions (``owner`` >= 0)."""
    out = [Passage("v", *run, *_ends(~floor, run)) for run in _line_runs(owner, floor)]
    solid_t = np.ascontiguousarray(~floor.T)
    for run in _line_runs(np.ascontiguousarray(owner.T), np.ascontiguousarray(floor.T)):
        out.append(Passage("h", *run, *_ends(solid_t, run)))
    return out


def _line_runs(owner: NDArray[np.int32], floor: BoolGrid) -> list[tuple[int, int, int, tuple[int, int]]]:
    """(line, lo, hi, (low label, high label)) for vertical lines between columns."""
    a, b = owner[:, :-1], owner[:, 1:]
    contact = (a != b) & (a >= 0) & (b >= 0) & floor[:, :-1] & floor[:, 1:]
    runs = []
    for c in np.flatnonzero(contact.any(axis=0)).tolist():
        rows = np.flatnonzero(contact[:, c]).tolist()
        pairs = [(int(a[r, c]), int(b[r, c])) for r in rows]
        start = 0
        for k in range(1, len(rows) + 1):
            if k == len(rows) or rows[k] != rows[k - 1] + 1 or pairs[k] != pairs[k - 1]:
                runs.append((c + 1, rows[start], rows[k - 1] + 1, pairs[start]))
                start = k
    return runs


def _solid(solid: BoolGrid, rows: slice, cols: slice) -> bool:
    """All cells of the window are solid (the part beyond the grid counts as solid)."""
    h, w = solid.shape
    return bool(solid[max(rows.start, 0):min(rows.stop, h), max(cols.start, 0):min(cols.stop, w)].all())


def _ends(solid: BoolGrid, run: tuple[int, int, int, tuple[int, int]]) -> tuple[bool, int]:
    line, lo, hi, _ = run
    h, _ = solid.shape

    def closed(r: int) -> bool:
        return r < 0 or r >= h or bool(solid[r, line - 1] or solid[r, line])

    depth = 0
    for d in range(1, MAX_DOOR_DEPTH_CELLS + 1):
        cols = slice(line - d, line + d)
        if not (_solid(solid, slice(hi, hi + d), cols) and _solid(solid, slice(lo - d, lo), cols)):
            break
        depth = d
    return closed(lo - 1) and closed(hi), depth
