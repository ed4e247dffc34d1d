"""The FinderMaps facade: a whole episode's maps, determinism, targets dropping out."""

import functools
import math
from collections.abc import Sequence

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from finder.mapping.grid import GridSpec
from finder.mapping.maps import FinderMaps
from finder.mapping.scene_map import ScoreError
from finder.types import Detection, Pose2D, RgbdFrame

from .scenes import KINECT_160, Box, camera_pose, observe, room_with_corridor

SPEC = GridSpec.centered(20.0, 20.0)


class TableEmbedder:
    """Unit vectors from a fixed table (texts not in it get a seeded random direction)."""

    def __init__(self) -> None:
        self.table = {
            "tv": [1.0, 0.0, 0.0], "couch": [0.6, 0.8, 0.0], "bed": [0.0, 0.0, 1.0], "nightstand": [0.0, 0.6, 0.8]
        }
        self.calls: list[list[str]] = []

    def embed(self, texts: Sequence[str]) -> np.ndarray:
        self.calls.append(list(texts))
        rows = []
        for t in texts:
            v = np.array(self.table.get(t) or np.random.default_rng(sum(map(ord, t))).normal(size=3))
            rows.append(v / np.linalg.norm(v))
        return np.array(rows, np.float32)


def _scene() -> list[Box]:
    furniture = [Box(1.0, 1.6, -0.3, 0.3, 0.0, 0.5, "couch"), Box(-1.6, -1.0, 1.0, 1.6, 0.0, 0.6, "bed")]
    return [*room_with_corridor(), *furniture]


@functools.cache
def _scan() -> list[tuple[RgbdFrame, list[Detection]]]:
    """A 360 deg scan from the origin (rendered once for the whole module)."""
    return [observe(_scene(), camera_pose(0.0, 0.0, k * math.pi / 4), KINECT_160) for k in range(8)]


def _episode(targets: Sequence[str] = ("tv", "nightstand")) -> FinderMaps:
    maps = FinderMaps(SPEC, TableEmbedder(), targets)
    for k, (f, dets) in enumerate(_scan()):
        maps.update(f, dets, {"tv": 0.1 * k, "nightstand": 0.05})
    return maps


def _empty_frame() -> RgbdFrame:
    return observe([], camera_pose(0.0, 0.0, 0.0), KINECT_160)[0]


def test_episode_builds_every_map_and_is_deterministic() -> None:
    a, b = _episode(), _episode()
    assert a.semantic.labels == ("couch", "bed")
    assert np.array_equal(a.occupancy_grid().data, b.occupancy_grid().data)
    assert np.array_equal(a.scene.values, b.scene.values) and np.array_equal(a.unified(), b.unified())
    unified = a.unified()
    assert unified.shape == SPEC.shape and np.all(np.isfinite(unified))
    assert unified.min() >= 0.0 and unified.max() <= 4.0 + 1e-5  # 2 targets x (StO + OtO), each in [0, 1]
    # The couch is seen: its cells carry couch evidence, and OtO for "tv" (cos 0.6) is highest there.
    couch = a.semantic.channel("couch")
    assert couch.max() > 0.4
    oto_tv = a.oto()[0]
    assert np.unravel_index(np.argmax(oto_tv), SPEC.shape) in set(zip(*np.nonzero(couch == couch.max()), strict=True))
    np.testing.assert_allclose(a.cooccurrence_matrix(), [[0.6, 0.48], [0.0, 0.8]], atol=1e-6)


def test_dropping_a_found_target_removes_its_channels() -> None:
    maps = _episode()
    before = maps.scene.values[1].copy()
    maps.drop_target("tv")
    assert maps.targets == ("nightstand",) and maps.scene.values.shape[0] == 1
    assert np.array_equal(maps.scene.values[0], before)
    assert maps.cooccurrence_matrix().shape == (2, 1) and maps.oto().shape == (1, *SPEC.shape)
    maps.update(_empty_frame(), [], {"nightstand": 0.3})  # "tv" no longer needed
    with pytest.raises(ScoreError, match="missing"):
        maps.update(_empty_frame(), [], {"tv": 0.3})


def test_priorities_scale_a_targets_share_of_the_unified_map() -> None:
    maps = _episode()
    base = maps.unified()
    maps.set_targets(maps.targets, {"tv": 0.0})
    only_nightstand = maps.unified()
    maps.set_targets(maps.targets, {"tv": 1.0, "nightstand": 0.0})
    only_tv = maps.unified()
    np.testing.assert_allclose(only_tv + only_nightstand, base, atol=1e-5)
    with pytest.raises(ScoreError, match="priority"):
        maps.set_targets(maps.targets, {"tv": -1.0})


def test_embeddings_are_computed_once_per_text_and_W_only_on_change() -> None:
    maps = _episode()
    emb = maps.cooccurrence._embedder
    assert isinstance(emb, TableEmbedder)
    texts = [t for call in emb.calls for t in call]
    assert sorted(texts) == sorted(set(texts))  # nobody embedded twice
    maps.unified()
    n = maps.cooccurrence.recomputations
    maps.unified()
    maps.frontiers(Pose2D(0, 0, 0))
    assert maps.cooccurrence.recomputations == n
    maps.semantic.add_labels(["lamp"])
    maps.unified()
    assert maps.cooccurrence.recomputations == n + 1


def test_empty_maps_have_no_frontiers_and_a_zero_unified_map() -> None:
    maps = FinderMaps(SPEC, TableEmbedder(), ["tv"])
    assert maps.frontiers(Pose2D(0, 0, 0)) == [] and not maps.unified().any()


@settings(max_examples=10, deadline=None)
@given(
    st.floats(-1.5, 1.5),
    st.floats(-1.5, 1.5),
    st.floats(-math.pi, math.pi),
    st.lists(st.floats(-1.0, 1.0), min_size=2, max_size=2),
)
def test_invariants_hold_for_random_poses_and_scores(x: float, y: float, yaw: float, scores: list[float]) -> None:
    maps = FinderMaps(SPEC, TableEmbedder(), ["tv", "bed"])
    boxes = _scene()
    for k in range(2):
        maps.update(*observe(boxes, camera_pose(x, y, yaw + k), KINECT_160), scores)
    assert np.all(maps.scene.confidence >= 0.0) and np.all(maps.scene.confidence <= 1.0 + 1e-6)
    assert np.all(np.isfinite(maps.scene.values))
    ev = maps.semantic.evidence
    assert np.all(ev >= 0.0) and np.all(ev <= 1.0)
    u = maps.unified()
    assert np.all(np.isfinite(u)) and u.min() >= -1e-6
    g = maps.occupancy_grid().data
    assert set(np.unique(g).tolist()) <= set(range(-1, 101))
    for f in maps.frontiers(Pose2D(x, y, yaw)):
        assert math.isfinite(f.value) and f.distance_m >= 0.0
