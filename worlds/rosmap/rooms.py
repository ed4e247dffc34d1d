"""Rooms from a map's free space, split at its narrow passages (pure numpy/scipy).

The caller passes the free space with its small islands filled (specks, pillars: solid pieces
not joined to the walls), so that noise does not split rooms; larger islands (a block of walls
with doorways, or furniture drawn in the map) take part like any wall.

1. Cores: free cells farther than half of ``max_door_width_m`` from any solid cell, so that every
   opening up to that width separates cores.
2. The cores grow back over the free space by geodesic (4-neighbour) distance.
3. Where two grown labels touch, the free space is cut along the narrowest axis-aligned grid line
   near the contact (a doorway's centre line), if that line is at most ``max_door_width_m`` long.
4. Rooms are the 4-connected pieces of free space between the cuts. A piece under
   ``min_room_area_m2`` loses the cut to its largest neighbour (it joins it), smallest first. A
   room that encloses other rooms (an island) is cut along the island's lower edge, so that every
   room's outline is a simple polygon.
5. ``smooth_regions`` then lets each room claim the solid cells that fill its small notches (a
   square closing, grown until the outline has at most ``max_vertices`` corners) and its holes,
   and removes corner-only contacts; free cells never change room.

Corridors narrower than ``max_door_width_m`` hold no core: they are shared out among the rooms
they join, with a cut at their narrowest point.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from finder.errors import ConfigError
from worlds.rosmap.cells import BoolGrid, Corner, _run, find_passages, pinches, trace_outline
from worlds.rosmap.map_file import RosMapError

Labels = NDArray[np.int32]  # -1 outside, else 0..n-1


@dataclass(frozen=True)
class SegmentConfig:
    max_door_width_m: float = 1.3  # openings up to this width separate rooms
    min_room_area_m2: float = 1.5

    def __post_init__(self) -> None:
        if not (math.isfinite(self.max_door_width_m) and self.max_door_width_m > 0.0):
            raise ConfigError(f"max_door_width_m must be positive, got {self.max_door_width_m}")
        if not (math.isfinite(self.min_room_area_m2) and self.min_room_area_m2 >= 0.0):
            raise ConfigError(f"min_room_area_m2 must be >= 0, got {self.min_room_area_m2}")


@dataclass(frozen=True)
class Cut:
    """``axis`` "v": severs columns line - 1 | line over rows lo..hi-1; "h": rows, over columns."""

    axis: str
    line: int
    lo: int
    hi: int


def largest_component(free: BoolGrid) -> BoolGrid:
    labels, n = ndimage.label(free)
    if n == 0:
        return np.zeros_like(free)
    return np.asarray(labels == int(np.bincount(labels.ravel())[1:].argmax()) + 1)


def label_with_cuts(mask: BoolGrid, cuts: list[Cut]) -> Labels:
    """4-connected pieces of ``mask`` with neighbours across each cut severed (on a 2x grid)."""
    fine = np.repeat(np.repeat(mask, 2, axis=0), 2, axis=1)
    for cut in cuts:
        if cut.axis == "v":
            fine[2 * cut.lo:2 * cut.hi, 2 * cut.line - 1] = False
        else:
            fine[2 * cut.line - 1, 2 * cut.lo:2 * cut.hi] = False
    coarse = ndimage.label(fine)[0][::2, ::2]
    dense = np.full(int(coarse.max()) + 1, -1, np.int32)  # renumber 0..n-1 in order, outside -1
    present = np.unique(coarse[coarse > 0])
    dense[present] = np.arange(present.size, dtype=np.int32)
    return np.asarray(dense[coarse])


def segment_free_space(free: BoolGrid, resolution_m: float, cfg: SegmentConfig | None = None) -> Labels:
    """Room labels of the (connected) free space ``free``: see the module docstring."""
    cfg = cfg or SegmentConfig()
    cuts = _door_cuts(free, cfg.max_door_width_m / resolution_m)
    cuts = _merge_small(free, cuts, cfg.min_room_area_m2 / resolution_m**2)
    for _ in range(64):
        labels = label_with_cuts(free, cuts)
        extra = _enclosure_cuts(labels)
        if not extra:
            return labels
        cuts = cuts + extra
    raise RosMapError("the map's rooms enclose each other too deeply to split: give labelled rooms (--rooms-file)")


def _geodesic_labels(seeds: NDArray[np.int32], mask: BoolGrid) -> Labels:
    """Each cell of ``mask`` takes the label (> 0 in ``seeds``) of its geodesically nearest seed, minus 1."""
    index = np.full(mask.shape, -1, np.int64)
    index[mask] = np.arange(int(mask.sum()))
    right, up = mask[:, :-1] & mask[:, 1:], mask[:-1, :] & mask[1:, :]
    src = np.concatenate([index[:, :-1][right], index[:-1, :][up]])
    dst = np.concatenate([index[:, 1:][right], index[1:, :][up]])
    n = int(mask.sum())
    graph = csr_matrix((np.ones(src.size), (src, dst)), shape=(n, n))
    node_seed = seeds[mask]
    _, _, sources = dijkstra(graph, directed=False, indices=np.flatnonzero(node_seed > 0), unweighted=True,
                             min_only=True, return_predecessors=True)
    out = np.full(mask.shape, -1, np.int32)
    out[mask] = np.where(sources >= 0, node_seed[np.maximum(sources, 0)] - 1, -1)
    return out


def _door_cuts(free: BoolGrid, max_cells: float) -> list[Cut]:
    distance = ndimage.distance_transform_edt(np.pad(free, 1))[1:-1, 1:-1]
    cores, n = ndimage.label(distance > max_cells / 2)
    if n < 2:
        return []
    grown = _geodesic_labels(cores.astype(np.int32), free)
    reach = math.ceil(max_cells / 2) + 1
    cuts: list[Cut] = []
    used = np.zeros(free.shape, bool)
    contacts = sorted(find_passages(grown, free), key=lambda p: (p.lo - p.hi, p.axis, p.line, p.lo))
    for contact in contacts:
        transpose = contact.axis == "h"
        mask = free.T if transpose else free
        found = _narrowest(mask, contact.line, (contact.lo + contact.hi - 1) // 2, reach, max_cells)
        if found is None:
            continue
        cut = Cut(contact.axis, *found)
        cells = _cut_cells(cut, free.shape)
        if used[cells].any():
            continue
        used[cells] = True
        cuts.append(cut)
    return cuts


def _narrowest(mask: BoolGrid, line_c: int, along: int, reach: int, max_cells: float) -> tuple[int, int, int] | None:
    """(line, lo, hi) of the shortest run through row ``along`` of cells free on both sides of a
    vertical line near ``line_c``: the middle of the shortest plateau nearest ``line_c``."""
    lengths: dict[int, tuple[int, int]] = {}
    for line in range(max(1, line_c - reach), min(mask.shape[1] - 1, line_c + reach) + 1):
        both = mask[:, line - 1] & mask[:, line]
        if both[along]:
            lengths[line] = (along - _run(both[along::-1]) + 1, along + _run(both[along:]))
    if not lengths:
        return None
    shortest = min(hi - lo for lo, hi in lengths.values())
    if shortest > max_cells + 1e-9:
        return None
    best = [line for line, (lo, hi) in sorted(lengths.items()) if hi - lo == shortest]
    plateaus: list[list[int]] = []
    for line in best:
        if plateaus and line == plateaus[-1][-1] + 1 and lengths[line] == lengths[plateaus[-1][-1]]:
            plateaus[-1].append(line)
        else:
            plateaus.append([line])
    plateau = min(plateaus, key=lambda p: (min(abs(v - line_c) for v in p), p[0]))
    line = plateau[(len(plateau) - 1) // 2]
    return (line, *lengths[line])


def _cut_cells(cut: Cut, shape: tuple[int, int], margin: int = 0) -> tuple[slice, slice]:
    """The cells on both sides of a cut, grown by ``margin``."""
    lines = slice(max(cut.line - 1 - margin, 0), cut.line + 1 + margin)
    along = slice(max(cut.lo - margin, 0), cut.hi + margin)
    return (along, lines) if cut.axis == "v" else (lines, along)


def _sides(cut: Cut, labels: Labels) -> tuple[int, int]:
    if cut.axis == "v":
        return int(labels[cut.lo, cut.line - 1]), int(labels[cut.lo, cut.line])
    return int(labels[cut.line - 1, cut.lo]), int(labels[cut.line, cut.lo])


def _merge_small(free: BoolGrid, cuts: list[Cut], min_cells: float) -> list[Cut]:
    while True:
        labels = label_with_cuts(free, cuts)
        areas = np.bincount(labels[labels >= 0])
        small = [k for k in np.argsort(areas, kind="stable").tolist() if areas[k] < min_cells]
        for k in small:
            touching = [(areas[b if a == k else a], i) for i, c in enumerate(cuts)
                        for a, b in [_sides(c, labels)] if k in (a, b) and a != b]
            if touching:
                drop = max(touching)[1]
                cuts = cuts[:drop] + cuts[drop + 1:]
                break
        else:
            return cuts


def _enclosure_cuts(labels: Labels) -> list[Cut]:
    """Cuts along the grid line of the lower edge of the first island of other rooms found inside a
    room, through that room on both sides of the island (open boundaries, not doorways)."""
    for k in range(int(labels.max()) + 1):
        rows, cols = np.nonzero(labels == k)
        r0, c0 = int(rows.min()), int(cols.min())
        window = labels[r0:int(rows.max()) + 1, c0:int(cols.max()) + 1]
        region = window == k
        holes, n = ndimage.label(ndimage.binary_fill_holes(region) & ~region)
        for j in range(1, n + 1):
            if not (window[holes == j] >= 0).any():
                continue
            line = int(np.flatnonzero((holes == j).any(axis=1))[0])  # along the island's lower edge
            both = region[line - 1] & region[line]
            edges = np.flatnonzero(np.diff(np.concatenate([[0], both.astype(np.int8), [0]])))
            return [Cut("h", r0 + line, c0 + int(a), c0 + int(b)) for a, b in zip(edges[::2], edges[1::2], strict=True)]
    return []


def smooth_regions(labels: Labels, max_side_cells: int, max_vertices: int) -> tuple[Labels, list[list[Corner]]]:
    """Each room also claims solid cells (-1 in ``labels``) that fill its notches and holes; returns
    the owners and each room's outline (corners, counter-clockwise). Free cells keep their room."""
    owner = labels.copy()
    outlines: list[list[Corner]] = []
    for k in range(int(labels.max()) + 1):
        rows, cols = np.nonzero(labels == k)
        pad = max_side_cells + 2
        win = (slice(max(int(rows.min()) - pad, 0), int(rows.max()) + pad + 1),
               slice(max(int(cols.min()) - pad, 0), int(cols.max()) + pad + 1))
        own, allowed = owner[win] == k, (owner[win] == -1) | (owner[win] == k)
        try:
            region, outline = settle_region(own, allowed, 1)
        except ValueError as error:
            raise RosMapError(f"the room at cells ({int(rows[0])}, {int(cols[0])}) has no simple outline: {error}; "
                              "give labelled rooms (--rooms-file)") from error
        for side in range(3, max_side_cells + 1, 2):
            if len(outline) <= max_vertices:
                break
            try:
                region, outline = settle_region(own, allowed, side)
            except ValueError:
                break
        owner[win][region] = k
        r0, c0 = win[0].start, win[1].start
        outlines.append([(r + r0, c + c0) for r, c in outline])
    return owner, outlines


def settle_region(own: BoolGrid, allowed: BoolGrid, side: int) -> tuple[BoolGrid, list[Corner]]:
    """``own`` closed by a ``side`` square, holes filled and corner contacts removed, within ``allowed``."""
    region = own.copy()
    if side > 1:
        closed = ndimage.binary_closing(np.pad(own, side), np.ones((side, side), bool))[side:-side, side:-side]
        region |= closed & allowed
    for _ in range(100):
        holes, n = ndimage.label(ndimage.binary_fill_holes(region) & ~region)
        for j in range(1, n + 1):
            if allowed[holes == j].all():
                region |= holes == j
        pieces, _ = ndimage.label(region)
        region = np.isin(pieces, np.unique(pieces[own]))
        windows = np.argwhere(pinches(region))
        if windows.size == 0:
            return region, trace_outline(region)
        for r, c in windows.tolist():
            for cell in ((r, c + 1), (r + 1, c)) if region[r, c] else ((r, c), (r + 1, c + 1)):
                if allowed[cell] and not region[cell]:
                    region[cell] = True
                    break
            else:
                raise ValueError("a room's outline touches itself where two other rooms meet")
    raise ValueError("a room's outline could not be made simple")
