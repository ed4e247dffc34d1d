"""Semantic map: evidence by hand, decay only where seen, growing vocabulary, bad masks."""

import functools
import math

import numpy as np
import pytest

from finder.mapping.grid import GridSpec
from finder.mapping.occupancy import OccupancyMap
from finder.mapping.projection import DepthProjector, FrameError
from finder.mapping.semantic import SemanticConfig, SemanticMap
from finder.mapping.visibility import VisibilityConfig, compute_visibility
from finder.types import Detection, RgbdFrame

from .scenes import Box, camera_pose, frame, observe

SPEC = GridSpec.centered(20.0, 20.0)
CHAIR = Box(1.5, 1.9, -0.2, 0.2, 0.0, 0.8, "chair")


@functools.cache
def _observe(yaw: float) -> tuple[RgbdFrame, list[Detection]]:
    return observe([CHAIR], camera_pose(0.025, 0.025, yaw))


def _step(sem: SemanticMap, yaw: float, with_detection: bool, score: float = 0.8) -> None:
    f, found = _observe(yaw)
    proj = DepthProjector(2).project(f)
    occ = OccupancyMap(SPEC)
    vis = compute_visibility(SPEC, proj, *occ.obstacle_hits(proj), VisibilityConfig())
    dets = [Detection(d.label, score, d.box_xyxy_px, d.mask) for d in found]
    sem.update(proj, dets if with_detection else [], vis)


@pytest.mark.slow
def test_evidence_accumulates_saturates_and_decays_only_in_view() -> None:
    sem = SemanticMap(SPEC)
    _step(sem, 0.0, True)
    chair = sem.channel("chair")
    cells = chair > 0
    x, y = SPEC.cell_to_world(*np.nonzero(cells))
    assert np.all((x >= 1.45) & (x <= 1.95) & (np.abs(y) <= 0.25))  # only where the chair is
    np.testing.assert_allclose(chair[cells], 0.4)  # 0.5 * 0.8 * (1 - 0)
    _step(sem, 0.0, True)
    np.testing.assert_allclose(sem.channel("chair")[cells], 0.64, atol=1e-6)  # 0.4 + 0.4 * 0.6
    _step(sem, math.pi, False)  # looking away: nothing decays
    np.testing.assert_allclose(sem.channel("chair")[cells], 0.64, atol=1e-6)
    _step(sem, 0.0, False)  # looking at it and not detecting it: decay by 10 %
    front = sem.channel("chair")[cells]
    assert np.isclose(front.max(), 0.576, atol=1e-6)
    for _ in range(30):
        _step(sem, 0.0, True, score=1.0)
    assert sem.channel("chair").max() <= 1.0 and sem.channel("chair").max() > 0.99


def test_vocabulary_grows_beyond_its_capacity_and_keeps_old_channels() -> None:
    sem = SemanticMap(SPEC, SemanticConfig(initial_capacity=1))
    _step(sem, 0.0, True)
    kept = sem.channel("chair").copy()
    sem.add_labels(["lamp", "tv", "chair"])
    assert sem.labels == ("chair", "lamp", "tv") and sem.evidence.shape == (3, *SPEC.shape)
    assert np.array_equal(sem.channel("chair"), kept)
    with pytest.raises(KeyError, match="sofa"):
        sem.channel("sofa")


def test_a_mask_of_the_wrong_shape_is_a_clear_error() -> None:
    sem = SemanticMap(SPEC)
    T = camera_pose(0.025, 0.025, 0.0)
    proj = DepthProjector(2).project(frame([CHAIR], T))
    vis = compute_visibility(SPEC, proj, *OccupancyMap(SPEC).obstacle_hits(proj), VisibilityConfig())
    with pytest.raises(FrameError, match=r"'chair'.*mask shape"):
        sem.update(proj, [Detection("chair", 0.9, (0, 0, 1, 1), np.ones((10, 10), bool))], vis)
    with pytest.raises(ValueError, match="hit_gain"):
        SemanticConfig(hit_gain=0.0)
