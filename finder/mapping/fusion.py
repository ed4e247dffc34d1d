"""Score fusion, paper Eq. 6: per-channel min-max normalisation, then a (weighted) sum.

Each per-target channel of StO and of OtO is normalised to [0, 1] on its own so that no target
dominates; a constant channel carries no information and becomes all zeros (never NaN). The
paper sums with equal weights; optional per-target priority weights scale each target's pair.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from finder.errors import ConfigError

FloatArray32 = NDArray[np.float32]


@dataclass(frozen=True)
class FusionConfig:
    use_scene_to_object: bool = True  # ablations of the paper's Table II switch these off
    use_object_to_object: bool = True

    def __post_init__(self) -> None:
        if not (self.use_scene_to_object or self.use_object_to_object):
            raise ConfigError("FusionConfig: at least one of StO and OtO must be used")


def minmax_normalise(
    channels: FloatArray32, extra_value: float | None = None
) -> tuple[FloatArray32, FloatArray32]:
    """Normalise each channel (axis 0) to [0, 1].

    ``extra_value`` is a value known to occur outside the given window (the zeros of a never
    observed region); it takes part in each channel's min and max. Returns the normalised
    channels and, per channel, the normalised ``extra_value`` (zeros if it is None).
    """
    k = channels.shape[0]
    flat = channels.reshape(k, -1)
    lo = flat.min(axis=1) if flat.shape[1] else np.zeros(k, np.float32)
    hi = flat.max(axis=1) if flat.shape[1] else np.zeros(k, np.float32)
    if extra_value is not None:
        lo = np.minimum(lo, extra_value)
        hi = np.maximum(hi, extra_value)
    span = hi - lo
    ok = span > 1e-12
    scale = np.where(ok, 1.0 / np.where(ok, span, 1.0), 0.0).astype(np.float32)
    shape = (k,) + (1,) * (channels.ndim - 1)
    out = (channels - lo.reshape(shape)) * scale.reshape(shape)
    outside = ((0.0 if extra_value is None else extra_value) - lo) * scale
    return out.astype(np.float32, copy=False), outside.astype(np.float32)


def fuse(
    sto: FloatArray32,
    oto: FloatArray32,
    weights: FloatArray32,
    config: FusionConfig,
    outside_is_zero: bool = False,
) -> tuple[FloatArray32, float]:
    """Eq. 6 over K x ... channels -> (the unified map over the window, its value outside).

    ``outside_is_zero`` says the window does not cover the whole map and both maps are zero
    outside it, so the normalisation must account for those zeros.
    """
    extra = 0.0 if outside_is_zero else None
    total = np.zeros(sto.shape[1:], dtype=np.float32)
    outside = 0.0
    for use, maps in ((config.use_scene_to_object, sto), (config.use_object_to_object, oto)):
        if not use or maps.shape[0] == 0:
            continue
        normed, out = minmax_normalise(maps, extra)
        for j in range(normed.shape[0]):  # K is small; a BLAS call here stalls on a busy machine
            total += np.float32(weights[j]) * normed[j]
        outside += float(weights @ out)
    return total, outside
