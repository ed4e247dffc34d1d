"""Hand-computed and cross-checked optimal multi-object path lengths."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from twin.trials.metrics import optimal_visit_length, subset_visit_length


def _line(start_x: float, xs: list[float]) -> tuple[np.ndarray, np.ndarray]:
    pts = np.asarray(xs, dtype=float)
    return np.abs(pts - start_x), np.abs(pts[:, None] - pts[None, :])


@pytest.mark.parametrize("solver", ["brute", "held_karp"])
def test_line_of_instances_goes_to_the_near_end_first(solver: str) -> None:
    # start at 0; targets at -1, 2, 5 (one instance each): go left 1, then right 6 = 7 (right first: 5 + 6 = 11)
    start, pair = _line(0.0, [-1.0, 2.0, 5.0])
    assert optimal_visit_length(start, pair, [0, 1, 2], solver=solver) == pytest.approx(7.0)  # type: ignore[arg-type]


@pytest.mark.parametrize("solver", ["brute", "held_karp"])
def test_nearest_instance_is_not_always_optimal(solver: str) -> None:
    # start at 0. Target A: instances at -1 (near) and +3. Target B: one instance at +4.
    # Greedy-nearest: 0 -> -1 -> 4 = 1 + 5 = 6. Optimal: 0 -> 3 -> 4 = 4.
    start, pair = _line(0.0, [-1.0, 3.0, 4.0])
    assert optimal_visit_length(start, pair, [0, 0, 1], solver=solver) == pytest.approx(4.0)  # type: ignore[arg-type]


def test_two_dimensional_hand_case() -> None:
    # start (0,0); target 0 at (3,0) or (0,1); target 1 at (0,4). Best: (0,1) -> (0,4) = 1 + 3 = 4.
    pts = np.array([[3.0, 0.0], [0.0, 1.0], [0.0, 4.0]])
    start = np.linalg.norm(pts, axis=1)
    pair = np.linalg.norm(pts[:, None] - pts[None], axis=2)
    assert optimal_visit_length(start, pair, [0, 0, 1]) == pytest.approx(4.0)


def test_unreachable_target_gives_inf() -> None:
    start = np.array([1.0, math.inf])
    pair = np.array([[0.0, math.inf], [math.inf, 0.0]])
    assert optimal_visit_length(start, pair, [0, 1]) == math.inf
    assert optimal_visit_length(start, pair, [0, 1], solver="held_karp") == math.inf


def test_target_without_instance_gives_inf_when_k_is_given() -> None:
    assert optimal_visit_length([1.0], [[0.0]], [0], n_targets=2) == math.inf
    assert optimal_visit_length([1.0], [[0.0]], [0]) == pytest.approx(1.0)


def test_no_targets_is_zero_and_bad_shapes_raise() -> None:
    assert optimal_visit_length(np.zeros(0), np.zeros((0, 0)), np.zeros(0, dtype=int)) == 0.0
    with pytest.raises(ValueError, match="shape"):
        optimal_visit_length([1.0, 2.0], [[0.0]], [0, 1])
    with pytest.raises(ValueError, match=">= 0"):
        optimal_visit_length([-1.0], [[0.0]], [0])


def _random_case(rng: np.random.Generator, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    counts = rng.integers(1, 4, size=k)
    target = np.repeat(np.arange(k), counts)
    pts = rng.uniform(0.0, 10.0, size=(target.size + 1, 2))
    dist = np.linalg.norm(pts[:, None] - pts[None], axis=2) * rng.uniform(1.0, 1.3, size=(target.size + 1,) * 2)
    return dist[0, 1:], dist[1:, 1:], target


def _exhaustive(start: np.ndarray, pair: np.ndarray, target: np.ndarray, k: int) -> float:
    groups = [np.flatnonzero(target == t) for t in range(k)]
    best = math.inf
    for order in itertools.permutations(range(k)):
        for choice in itertools.product(*(groups[t] for t in order)):
            length = start[choice[0]] + sum(pair[a, b] for a, b in itertools.pairwise(choice))
            best = min(best, float(length))
    return best


@pytest.mark.parametrize("seed", range(25))
def test_brute_force_and_held_karp_agree_on_random_cases(seed: int) -> None:
    rng = np.random.default_rng(seed)
    k = int(rng.integers(1, 6))
    start, pair, target = _random_case(rng, k)
    brute = optimal_visit_length(start, pair, target, solver="brute")
    held_karp = optimal_visit_length(start, pair, target, solver="held_karp")
    assert brute == pytest.approx(held_karp, rel=1e-12)
    if k <= 4:
        assert brute == pytest.approx(_exhaustive(start, pair, target, k), rel=1e-12)


def test_auto_uses_held_karp_beyond_six_targets_and_matches_brute() -> None:
    rng = np.random.default_rng(7)
    start, pair, target = _random_case(rng, 7)
    assert optimal_visit_length(start, pair, target) == pytest.approx(
        optimal_visit_length(start, pair, target, solver="brute"), rel=1e-12
    )


def test_subset_length_visits_only_the_found_targets() -> None:
    start, pair = _line(0.0, [-1.0, 2.0, 5.0])
    assert subset_visit_length(start, pair, [0, 1, 2], [2]) == pytest.approx(5.0)
    assert subset_visit_length(start, pair, [0, 1, 2], [0, 1]) == pytest.approx(4.0)
    assert subset_visit_length(start, pair, [0, 1, 2], []) == 0.0
