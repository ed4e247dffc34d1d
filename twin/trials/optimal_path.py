"""The optimal multi-object path length ``l`` of MSPL (paper Eq. 7).

``l`` is the shortest path from the start that visits ONE instance of EVERY target (no return to
the start), minimised over the target order and over the instance chosen for each target: a
generalised travelling-salesman path. Two exact solvers:

* ``brute``: every permutation of the K targets, each scored by a layered dynamic programme over
  that target order's instances (O(K! * K * n^2) for n instances per target); used for K <= 6.
* ``held_karp``: dynamic programme over (visited target subset, last instance)
  (O(2^K * I^2) for I instances in total); used beyond.

Distances are plain arrays in metres (geodesics on the ground-truth map, computed elsewhere), so
both solvers are pure and agree exactly on the same input.
"""

from __future__ import annotations

import itertools
import math
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
Solver = Literal["auto", "brute", "held_karp"]

BRUTE_FORCE_MAX_TARGETS = 6
HELD_KARP_MAX_TARGETS = 16  # 2^16 subsets x I^2: beyond this the exact search is not practical


def _validated(
    start_to_instance: ArrayLike, instance_to_instance: ArrayLike, instance_target: ArrayLike, n_targets: int | None
) -> tuple[FloatArray, FloatArray, IntArray, int]:
    start = np.asarray(start_to_instance, dtype=np.float64)
    pair = np.asarray(instance_to_instance, dtype=np.float64)
    target = np.asarray(instance_target)
    if start.ndim != 1:
        raise ValueError(f"start_to_instance must be 1-D (I,), got shape {start.shape}")
    n = start.shape[0]
    if pair.shape != (n, n):
        raise ValueError(f"instance_to_instance must have shape ({n}, {n}), got {pair.shape}")
    if target.shape != (n,):
        raise ValueError(f"instance_target must have shape ({n},), got {target.shape}")
    if n and not np.issubdtype(target.dtype, np.integer):
        raise ValueError(f"instance_target must hold integer target indices, got dtype {target.dtype}")
    target = target.astype(np.int64)
    if np.any(np.isnan(start)) or np.any(np.isnan(pair)) or np.any(start < 0) or np.any(pair < 0):
        raise ValueError("distances must be >= 0 (inf for unreachable), not negative or NaN")
    k = int(target.max()) + 1 if n else 0
    if n_targets is not None:
        if n and (target.min() < 0 or target.max() >= n_targets):
            raise ValueError(f"instance_target values must lie in 0..{n_targets - 1}")
        k = n_targets
    elif n and target.min() < 0:
        raise ValueError("instance_target values must be >= 0")
    return start, pair, target, k


def optimal_visit_length(
    start_to_instance: ArrayLike,
    instance_to_instance: ArrayLike,
    instance_target: ArrayLike,
    *,
    n_targets: int | None = None,
    solver: Solver = "auto",
) -> float:
    """Shortest path length from the start through one instance of every target (metres).

    Args:
        start_to_instance: (I,) distance from the start to each instance (inf if unreachable).
        instance_to_instance: (I, I) distance from instance i to instance j (need not be symmetric).
        instance_target: (I,) target index 0..K-1 of each instance.
        n_targets: K. Defaults to ``max(instance_target) + 1``; pass it so that a target without any
            instance makes the result inf instead of being silently dropped.
        solver: ``auto`` = brute force for K <= 6, Held-Karp beyond.

    Returns:
        The length, ``0.0`` for K = 0 and ``inf`` when some target cannot be reached.
    """
    start, pair, target, k = _validated(start_to_instance, instance_to_instance, instance_target, n_targets)
    if k == 0:
        return 0.0
    groups = [np.flatnonzero(target == t) for t in range(k)]
    if any(g.size == 0 for g in groups):
        return math.inf
    if solver == "auto":
        solver = "brute" if k <= BRUTE_FORCE_MAX_TARGETS else "held_karp"
    if solver == "brute":
        return _brute_force(start, pair, groups)
    if solver == "held_karp":
        if k > HELD_KARP_MAX_TARGETS:
            raise ValueError(f"Held-Karp over {k} targets needs 2^{k} subsets; at most {HELD_KARP_MAX_TARGETS}")
        return _held_karp(start, pair, target, k)
    raise ValueError(f"unknown solver {solver!r}; expected 'auto', 'brute' or 'held_karp'")


def _order_length(start: FloatArray, pair: FloatArray, groups: list[IntArray], order: tuple[int, ...]) -> float:
    """Layered DP for one target order: best cost of ending at each instance of the current layer."""
    prev = groups[order[0]]
    cost = start[prev]
    for t in order[1:]:
        cur = groups[t]
        cost = np.min(cost[:, None] + pair[np.ix_(prev, cur)], axis=0)
        prev = cur
    return float(np.min(cost))


def _brute_force(start: FloatArray, pair: FloatArray, groups: list[IntArray]) -> float:
    best = math.inf
    for order in itertools.permutations(range(len(groups))):
        best = min(best, _order_length(start, pair, groups, order))
    return best


def _held_karp(start: FloatArray, pair: FloatArray, target: IntArray, k: int) -> float:
    """``cost[mask, i]``: shortest path from the start that visits the targets in ``mask``, ending at i."""
    n = start.shape[0]
    bit = np.left_shift(1, target)  # (I,) the subset bit of each instance's target
    cost = np.full((1 << k, n), math.inf)
    cost[bit, np.arange(n)] = start
    for mask in range(1, 1 << k):
        here = cost[mask]
        if not np.any(np.isfinite(here)):
            continue
        arrive = np.min(here[:, None] + pair, axis=0)  # (I,) best arrival at each instance j from this mask
        new = (bit & mask) == 0
        nxt = mask | bit[new]
        cols = np.flatnonzero(new)
        np.minimum.at(cost, (nxt, cols), arrive[new])
    return float(np.min(cost[(1 << k) - 1]))


def subset_visit_length(
    start_to_instance: ArrayLike,
    instance_to_instance: ArrayLike,
    instance_target: ArrayLike,
    targets: ArrayLike,
    *,
    solver: Solver = "auto",
) -> float:
    """``optimal_visit_length`` restricted to the given target indices (e.g. the found ones, for PPL)."""
    start, pair, target, _ = _validated(start_to_instance, instance_to_instance, instance_target, None)
    wanted = np.unique(np.asarray(targets, dtype=np.int64))
    if wanted.size == 0:
        return 0.0
    keep = np.isin(target, wanted)
    remap = np.searchsorted(wanted, target[keep])
    return optimal_visit_length(
        start[keep], pair[np.ix_(keep, keep)], remap, n_targets=int(wanted.size), solver=solver
    )
