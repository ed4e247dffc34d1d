"""Grid geodesic distances (8-connected, no corner cutting) with ``scipy.sparse.csgraph``.

An independent implementation of the shortest grid path, used to measure planner optimality.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from finder.planning.costmap import Costmap

FloatArray = NDArray[np.float64]


def _edges(free: NDArray[np.bool_]) -> tuple[NDArray[np.int64], NDArray[np.int64], FloatArray]:
    h, w = free.shape
    index = np.arange(h * w).reshape(h, w)
    src, dst, wgt = [], [], []
    for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
        r0, r1 = max(0, -dr), h - max(0, dr)
        c0, c1 = max(0, -dc), w - max(0, dc)
        a = (slice(r0, r1), slice(c0, c1))
        b = (slice(r0 + dr, r1 + dr), slice(c0 + dc, c1 + dc))
        ok = free[a] & free[b]
        if dr and dc:  # both side cells free: no squeezing between diagonal obstacles
            ok &= free[r0 + dr : r1 + dr, c0:c1] & free[r0:r1, c0 + dc : c1 + dc]
        src.append(index[a][ok])
        dst.append(index[b][ok])
        wgt.append(np.full(int(ok.sum()), math.sqrt(2.0) if dr and dc else 1.0))
    return np.concatenate(src), np.concatenate(dst), np.concatenate(wgt)


def geodesic_distance_field_m(costmap: Costmap, start_rc: tuple[int, int]) -> FloatArray:
    """Shortest 8-connected distance in metres from ``start_rc`` to every cell (inf if unreachable)."""
    sources = np.zeros(costmap.blocked.shape, dtype=bool)
    sources[start_rc] = True
    return geodesic_distance_from_cells_m(costmap, sources, only_free=False)


def geodesic_distance_from_cells_m(
    costmap: Costmap, sources: NDArray[np.bool_], only_free: bool = True
) -> FloatArray:
    """Shortest 8-connected distance in metres from the nearest ``sources`` cell to every cell.

    With ``only_free`` the blocked source cells are dropped (inf everywhere if none is left).
    """
    free = ~costmap.blocked
    h, w = free.shape
    starts = np.flatnonzero(sources & free if only_free else sources)
    if starts.size == 0:
        return np.full((h, w), np.inf)
    src, dst, wgt = _edges(free)
    graph = coo_matrix((wgt, (src, dst)), shape=(h * w, h * w)).tocsr()
    dist = dijkstra(graph, directed=False, indices=starts, min_only=True)
    return np.asarray(dist, dtype=np.float64).reshape(h, w) * costmap.spec.resolution_m
