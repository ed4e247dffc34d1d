"""The neighbourhood read-out of OtO: the best co-occurring label within the radius, else the mean (no information)."""

from __future__ import annotations

import numpy as np
import pytest

from finder.errors import ConfigError
from finder.mapping.cooccurrence import OtoConfig, neighbourhood_oto, oto_scores

CFG = OtoConfig(readout="neighbourhood", radius_m=1.0, evidence_min=0.5, coarse_cells=5)


def test_a_cell_reads_the_best_label_within_the_radius_and_the_mean_elsewhere() -> None:
    evidence = np.zeros((2, 40, 40), dtype=np.float32)  # 2 m x 2 m at 0.05 m: 8 x 8 blocks of 0.25 m
    evidence[0, 2, 2] = 0.9  # a sink in block (0, 0)
    evidence[1, 37, 37] = 0.9  # a sofa in block (7, 7)
    evidence[1, 2, 37] = 0.3  # a weak sofa in block (0, 7): below evidence_min, ignored
    W = np.array([[0.52, 0.10], [0.20, 0.61]], dtype=np.float32)  # rows sink, sofa; columns toilet, armchair
    out = neighbourhood_oto(evidence, W, 0.05, CFG)
    assert out.shape == (2, 40, 40)
    # toilet: the sink's block and blocks within 1 m (4 blocks) of it read 0.52; the sofa's corner reads 0.20
    assert out[0, 0, 0] == pytest.approx(0.52) and out[0, 19, 0] == pytest.approx(0.52)  # block (3, 0): 3 away
    assert out[0, 39, 39] == pytest.approx(0.20)
    # both labels 4 blocks away (block (4, 4) is sqrt(32) = 5.7 blocks from each): no information, the mean
    assert out[0, 22, 22] == pytest.approx((0.52 + 0.20) / 2) and out[1, 22, 22] == pytest.approx((0.10 + 0.61) / 2)
    assert out[1, 2, 39] == pytest.approx((0.10 + 0.61) / 2)  # the weak sofa counts for nothing


def test_cell_readout_is_eq5_and_bad_settings_are_refused() -> None:
    evidence = np.zeros((1, 10, 10), dtype=np.float32)
    evidence[0, 3, 3] = 1.0
    W = np.array([[0.4]], dtype=np.float32)
    assert oto_scores(evidence, W)[0, 3, 3] == pytest.approx(0.4) and oto_scores(evidence, W)[0, 0, 0] == 0.0
    assert neighbourhood_oto(np.zeros((0, 5, 5), np.float32), np.zeros((0, 2), np.float32), 0.05, CFG).shape == (
        2, 5, 5)
    with pytest.raises(ConfigError):
        OtoConfig(readout="everywhere")  # type: ignore[arg-type]
    with pytest.raises(ConfigError):
        OtoConfig(radius_m=0.0)
