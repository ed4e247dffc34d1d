"""Two of the pinned episodes (benchmarks/check_pinned.py), recomputed in CI and compared field by field with
the store: a package set other than constraints.txt's, or a change to the shared parts these two baselines
run on (simulation, sensor, maps, planning, evaluation), fails here when it is made. A change to one method
alone (Finder, the Oracle) shows only in the full check (``check_pinned.py``; ``--update`` rewrites the
store: say why in the commit)."""

from __future__ import annotations

import json

import pytest
from threadpoolctl import threadpool_limits

from twin.episode.pinned import PINNED, STORE, outcome
from twin.episode.run import run_episode

pytestmark = pytest.mark.slow


@pytest.mark.parametrize("name", ["cow-w0", "vlfm-w0"])  # 120 decision steps each, ~15 s
def test_a_pinned_episode_comes_out_as_stored(name: str) -> None:
    stored = json.loads(STORE.read_text())["episodes"][name]
    with threadpool_limits(limits=1):  # as the batch runner and check_pinned.py run episodes
        now = outcome(run_episode(PINNED[name]))
    assert now == stored
