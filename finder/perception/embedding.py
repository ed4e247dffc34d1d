"""Text embeddings: the interface the OtO map uses to relate scene objects to targets.

Implementations (a MiniLM sentence encoder, a deterministic offline fallback) live in their
own modules; the mapping code depends only on this Protocol.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray


@runtime_checkable
class TextEmbedder(Protocol):
    """Maps short texts (object names) to unit vectors whose dot products are cosine similarities."""

    def embed(self, texts: Sequence[str]) -> NDArray[np.float32]:
        """Embed ``texts`` -> float32 array of shape (len(texts), D) with L2-normalised rows."""
        ...
