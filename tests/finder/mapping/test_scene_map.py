"""StO map, Eq. 2-4, checked number by number on a 3 x 3 example worked out by hand."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from finder.mapping.grid import GridSpec
from finder.mapping.scene_map import SceneToObjectConfig, SceneToObjectMap, ScoreError

SPEC = GridSpec(0.0, 0.0, 1.0, 3, 3)
C_PREV = np.array([[0, 0.5, 1], [0.25, 0, 1], [0.5, 0.5, 0]], np.float32)
V_PREV = np.array([[0, 0.4, 0.8], [0.2, 0, 0.6], [1.0, 0.3, 0]], np.float32)
CONE = np.array([[1, 0.5, 0], [0.75, 0, 1], [0.5, 0.25, 0.5]], np.float32)


def _map(config: SceneToObjectConfig | None = None) -> SceneToObjectMap:
    m = SceneToObjectMap(SPEC, ["tv", "bed"], config)
    m.confidence[:] = C_PREV
    m.values[0] = V_PREV
    m.values[1] = V_PREV
    return m


def test_eq3_literal_eq4_by_hand() -> None:
    m = _map(SceneToObjectConfig(numerator="literal"))
    m.update(np.arange(9), CONE.ravel(), np.array([0.6, 0.2], np.float32))
    # Eq. 3 with V~ = C * S: (C * V~ + Cp * Vp) / (C + Cp), e.g. (2,1): (.25*.15 + .5*.3) / .75
    expected_tv = [[0.6, 0.35, 0.8], [0.3875, 0.0, 0.6], [0.65, 0.25, 0.3]]
    # Same for S = 0.2, e.g. (0,1): (.5*.1 + .5*.4) / 1 = .25; (1,0): (.75*.15 + .25*.2) / 1 = .1625
    expected_bed = [[0.2, 0.25, 0.8], [0.1625, 0.0, 0.4], [0.55, 0.216667, 0.1]]
    # Eq. 4: (C^2 + Cp^2) / (C + Cp), e.g. (2,1): (.0625 + .25) / .75
    expected_conf = [[1.0, 0.5, 1.0], [0.625, 0.0, 1.0], [0.5, 0.416667, 0.5]]
    np.testing.assert_allclose(m.values[0], expected_tv, atol=1e-6)
    np.testing.assert_allclose(m.values[1], expected_bed, atol=1e-6)
    np.testing.assert_allclose(m.confidence, expected_conf, atol=1e-6)


def test_the_default_reads_eq3_as_ref_23_the_raw_score_in_the_numerator() -> None:
    m = _map()
    m.update(np.arange(9), CONE.ravel(), np.array([0.6, 0.2], np.float32))
    # (C * S + Cp * Vp) / (C + Cp): (0,1) (.3 + .2) / 1; (2,2) .3 / .5; (2,1) (.15 + .15) / .75
    assert m.values[0, 0, 1] == pytest.approx(0.5)
    assert m.values[0, 2, 2] == pytest.approx(0.6)
    assert m.values[0, 2, 1] == pytest.approx(0.4)


def test_vlfm_fusion_of_two_observations_by_hand() -> None:
    """VLFM's code: the cone floored at 0.25, weak observations below the stored confidence ignored."""
    cfg = SceneToObjectConfig(min_confidence=0.25, decision_threshold=0.35)
    m = SceneToObjectMap(GridSpec(0.0, 0.0, 1.0, 1, 3), ["tv"], cfg)
    # First view: raw cones 1, 0.2, 0 -> 1, 0.4, not lit (0 stays unseen); score 0.8.
    m.update(np.arange(3), np.array([1.0, 0.2, 0.0], np.float32), np.array([0.8], np.float32))
    np.testing.assert_allclose(m.values[0, 0], [0.8, 0.8, 0.0], atol=1e-6)
    np.testing.assert_allclose(m.confidence[0], [1.0, 0.4, 0.0], atol=1e-6)
    # Second view, score 0.2, raw cones 0.04, 0.6, 0.04 -> 0.28, 0.7, 0.28.
    m.update(np.arange(3), np.array([0.04, 0.6, 0.04], np.float32), np.array([0.2], np.float32))
    # Cell 0: 0.28 < 0.35 and < 1.0: ignored. Cell 1: (0.4 * 0.8 + 0.7 * 0.2) / 1.1 = 0.418182,
    # C = (0.16 + 0.49) / 1.1 = 0.590909. Cell 2: unseen before, 0.28 > 0 stored: (0.28 * 0.2) / 0.28.
    np.testing.assert_allclose(m.values[0, 0], [0.8, 0.418182, 0.2], atol=1e-6)
    np.testing.assert_allclose(m.confidence[0], [1.0, 0.590909, 0.28], atol=1e-6)


def test_targets_keep_their_channels_when_the_list_changes() -> None:
    m = _map()
    m.values[1] = 7.0
    m.set_targets(["bed", "sofa"])
    assert m.targets == ("bed", "sofa")
    assert np.all(m.values[0] == 7.0) and np.all(m.values[1] == 0.0)
    m.drop_target("bed")
    assert m.targets == ("sofa",) and m.values.shape == (1, 3, 3)
    with pytest.raises(ScoreError, match="bed"):
        m.drop_target("bed")


def test_scores_must_match_the_targets() -> None:
    m = _map()
    assert m.score_vector({"bed": 0.1, "tv": 0.3}).tolist() == pytest.approx([0.3, 0.1])
    with pytest.raises(ScoreError, match="bed"):
        m.score_vector({"tv": 0.3})
    with pytest.raises(ScoreError, match="3 scene scores for 2"):
        m.score_vector([0.1, 0.2, 0.3])
    with pytest.raises(ScoreError, match="finite"):
        m.score_vector([0.1, float("nan")])
    with pytest.raises(ScoreError, match="duplicate"):
        m.set_targets(["tv", "tv"])


@settings(max_examples=60, deadline=None)
@given(
    st.lists(
        st.tuples(
            st.lists(st.floats(0.0, 1.0, width=32), min_size=9, max_size=9),
            st.floats(-1.0, 1.0, width=32),
        ),
        min_size=1,
        max_size=6,
    )
)
def test_invariants_over_random_sequences(frames: list[tuple[list[float], float]]) -> None:
    m = SceneToObjectMap(SPEC, ["tv"])
    seen_scores = []
    for cone, score in frames:
        m.update(np.arange(9), np.array(cone, np.float32), np.array([score], np.float32))
        seen_scores.append(score)
    assert np.all(np.isfinite(m.values)) and np.all(np.isfinite(m.confidence))
    assert np.all(m.confidence >= 0.0) and np.all(m.confidence <= 1.0 + 1e-6)
    # Each value is a convex combination of 0 and the observed C * S, so it stays within their hull.
    lo, hi = min(0.0, *seen_scores), max(0.0, *seen_scores)
    assert np.all(m.values >= lo - 1e-5) and np.all(m.values <= hi + 1e-5)
