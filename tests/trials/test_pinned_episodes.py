"""Two of the pinned episodes (benchmarks/check_pinned.py), recomputed in CI and compared field by field with
the store: a package set other than constraints.txt's, or a change to the shared parts these two baselines
run on (simulation, sensor, maps, planning, evaluation), fails here when it is made. A change to one method
alone (Finder, the Oracle) shows only in the full check (``check_pinned.py``; ``--update`` rewrites the
store: say why in the commit)."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path
from types import ModuleType

import pytest
from threadpoolctl import threadpool_limits

from twin.episode.run import run_episode

pytestmark = pytest.mark.slow

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "check_pinned.py"


def _check_pinned() -> ModuleType:
    spec = importlib.util.spec_from_file_location("check_pinned", SCRIPT)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("name", ["cow-w0", "vlfm-w0"])  # 120 decision steps each, ~15 s
def test_a_pinned_episode_comes_out_as_stored(name: str) -> None:
    pinned = _check_pinned()
    stored = json.loads(pinned.STORE.read_text())["episodes"][name]
    with threadpool_limits(limits=1):  # as the batch runner and check_pinned.py run episodes
        now = pinned.outcome(run_episode(pinned.PINNED[name]))
    assert now == stored
