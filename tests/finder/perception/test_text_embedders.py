"""Hashing fallback, the on-disk cache, prompts, the co-occurrence matrix and MiniLM (if installed)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pytest
from numpy.typing import NDArray

from finder.errors import ConfigError
from finder.perception.detector import WeightsNotFoundError
from finder.perception.embedding import TextEmbedder
from finder.perception.text_embedders import (
    CachedEmbedder,
    HashingEmbedder,
    MiniLmConfig,
    MiniLmEmbedder,
    apply_prompt,
    cooccurrence_matrix,
)


class CountingEmbedder:
    """One-hot per distinct text; records every batch it is asked for."""

    def __init__(self) -> None:
        self.calls: list[list[str]] = []
        self.index: dict[str, int] = {}

    def embed(self, texts: Sequence[str]) -> NDArray[np.float32]:
        self.calls.append(list(texts))
        out = np.zeros((len(texts), 16), dtype=np.float32)
        for i, t in enumerate(texts):
            out[i, self.index.setdefault(t, len(self.index))] = 1.0
        return out


def test_prompts_fill_the_placeholder() -> None:
    assert apply_prompt("a photo of a {x}", ["tv", "bed"]) == ["a photo of a tv", "a photo of a bed"]
    with pytest.raises(ConfigError, match="placeholder"):
        apply_prompt("a photo", ["tv"])


def test_hashing_embedder_is_deterministic_unit_norm_and_spelling_aware() -> None:
    e = HashingEmbedder()
    assert isinstance(e, TextEmbedder)
    a = e.embed(["toaster", "toasters", "bed", ""])
    assert a.shape == (4, 256) and a.dtype == np.float32
    np.testing.assert_allclose(np.linalg.norm(a, axis=1), 1.0, rtol=1e-5)
    np.testing.assert_array_equal(a, HashingEmbedder().embed(["toaster", "toasters", "bed", ""]))
    assert a[0] @ a[1] > 0.5 > abs(float(a[0] @ a[2]))
    assert e.embed([]).shape == (0, 256)


def test_cache_hits_on_the_second_call_and_across_instances(tmp_path: Path) -> None:
    inner = CountingEmbedder()
    cached = CachedEmbedder(inner, "counting", tmp_path)
    first = cached.embed(["tv", "sofa", "tv"])
    assert inner.calls == [["tv", "sofa"]] and (cached.hits, cached.misses) == (0, 3)
    second = cached.embed(["sofa", "tv"])
    assert inner.calls == [["tv", "sofa"]] and (cached.hits, cached.misses) == (2, 3)
    np.testing.assert_array_equal(second, first[[1, 0]])
    cached.close()
    again = CachedEmbedder(inner, "counting", tmp_path)
    np.testing.assert_array_equal(again.embed(["tv"]), first[:1])
    assert again.hits == 1 and len(inner.calls) == 1
    other_model = CachedEmbedder(inner, "another-model", tmp_path)
    other_model.embed(["tv"])
    assert other_model.misses == 1 and inner.calls[-1] == ["tv"]  # the key includes the model id


def test_cooccurrence_matrix_shape_and_values() -> None:
    e = CountingEmbedder()
    W = cooccurrence_matrix(e, ["tv", "sofa", "bed"], ["sofa", "tv"])
    np.testing.assert_array_equal(W, [[0.0, 1.0], [1.0, 0.0], [0.0, 0.0]])
    assert cooccurrence_matrix(e, [], ["tv"]).shape == (0, 1)


def test_missing_minilm_weights_are_a_clear_error(tmp_path: Path) -> None:
    with pytest.raises(WeightsNotFoundError, match="not found"):
        MiniLmEmbedder(MiniLmConfig(model_path=tmp_path / "nowhere"))


def test_minilm_cosines_are_the_published_cooccurrence_figures(minilm: MiniLmEmbedder) -> None:
    W = cooccurrence_matrix(
        minilm, ["couch", "refrigerator", "shoe rack", "nightstand"], ["tv", "toaster", "shoes", "bed"]
    )
    assert W.shape == (4, 4)
    np.testing.assert_allclose(np.diag(W), [0.48, 0.45, 0.72, 0.60], atol=0.02)
    assert minilm.embed(["tv"]).shape == (1, 384)
