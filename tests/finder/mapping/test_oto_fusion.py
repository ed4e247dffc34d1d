"""OtO (Eq. 5) against the explicit double loop; fusion (Eq. 6) normalisation properties."""

import numpy as np
import pytest

from finder.mapping.cooccurrence import CooccurrenceMatrix, EmbeddingError, oto_scores
from finder.mapping.fusion import FusionConfig, fuse, minmax_normalise


def test_oto_equals_the_explicit_double_loop() -> None:
    rng = np.random.default_rng(3)
    L, K, H, W_ = 7, 4, 5, 6
    M = rng.random((L, H, W_)).astype(np.float32)
    W = rng.uniform(-1, 1, (L, K)).astype(np.float32)
    expected = np.zeros((K, H, W_))
    for j in range(K):
        for i in range(L):
            expected[j] += M[i] * W[i, j]
    np.testing.assert_allclose(oto_scores(M, W), expected, rtol=1e-5, atol=1e-6)
    big = rng.random((3, 70, 70)).astype(np.float32)  # spans several column blocks
    np.testing.assert_allclose(oto_scores(big, W[:3]), np.einsum("lk,lhw->khw", W[:3], big), rtol=1e-5, atol=1e-6)
    assert oto_scores(np.zeros((0, 2, 2), np.float32), np.zeros((0, 3), np.float32)).shape == (3, 2, 2)


class _Fixed:
    def __init__(self, out: np.ndarray) -> None:
        self.out = out

    def embed(self, texts: object) -> np.ndarray:
        return self.out


def test_cosines_and_embedder_errors() -> None:
    vec = np.array([[3.0, 4.0], [1.0, 0.0]], np.float32)  # not unit length: re-normalised
    W = CooccurrenceMatrix(_Fixed(vec)).matrix(["couch"], ["tv"])
    assert W.shape == (1, 1) and W[0, 0] == pytest.approx(0.6)
    with pytest.raises(EmbeddingError, match="shape"):
        CooccurrenceMatrix(_Fixed(np.zeros(3, np.float32))).matrix(["a"], ["b"])
    with pytest.raises(EmbeddingError, match="zero"):
        CooccurrenceMatrix(_Fixed(np.zeros((2, 3), np.float32))).matrix(["a"], ["b"])


def test_channels_differing_by_a_constant_contribute_equally() -> None:
    rng = np.random.default_rng(1)
    a = rng.random((4, 5)).astype(np.float32)
    sto = np.stack([a, a + 5.0]).astype(np.float32)
    normed, _ = minmax_normalise(sto)
    np.testing.assert_allclose(normed[0], normed[1], atol=1e-6)
    unified, _ = fuse(sto, (sto * 0.5 - 2.0).astype(np.float32), np.ones(2, np.float32), FusionConfig())
    np.testing.assert_allclose(unified, 4.0 * normed[0], atol=1e-5)


def test_a_constant_channel_is_zero_not_nan_and_weights_scale() -> None:
    flat = np.full((2, 3, 3), 0.7, np.float32)
    normed, outside = minmax_normalise(flat)
    assert np.all(normed == 0.0) and np.all(outside == 0.0)
    ramp = np.arange(9, dtype=np.float32).reshape(1, 3, 3)
    u, _ = fuse(np.concatenate([ramp, ramp]), np.zeros((2, 3, 3), np.float32), np.array([2.0, 0.5], np.float32),
                FusionConfig())
    np.testing.assert_allclose(u, 2.5 * ramp[0] / 8.0, atol=1e-6)
    sto_only, _ = fuse(ramp, ramp + np.float32(1), np.ones(1, np.float32), FusionConfig(use_object_to_object=False))
    np.testing.assert_allclose(sto_only, ramp[0] / 8.0)
    with pytest.raises(ValueError, match="at least one"):
        FusionConfig(use_scene_to_object=False, use_object_to_object=False)


def test_windowed_fusion_equals_fusion_over_the_zero_padded_map() -> None:
    rng = np.random.default_rng(2)
    sto = rng.uniform(0.2, 0.9, (2, 4, 4)).astype(np.float32)
    oto = rng.uniform(-0.5, 0.5, (2, 4, 4)).astype(np.float32)
    full_sto = np.zeros((2, 8, 8), np.float32)
    full_oto = np.zeros((2, 8, 8), np.float32)
    full_sto[:, 2:6, 2:6], full_oto[:, 2:6, 2:6] = sto, oto
    w = np.array([1.0, 0.5], np.float32)
    full, _ = fuse(full_sto, full_oto, w, FusionConfig())
    inside, outside = fuse(sto, oto, w, FusionConfig(), outside_is_zero=True)
    np.testing.assert_allclose(inside, full[2:6, 2:6], atol=1e-6)
    np.testing.assert_allclose(full[0, 0], outside, atol=1e-6)
