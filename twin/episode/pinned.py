"""The pinned episodes: a handful of episodes whose rows are stored, so that a change which moves results
shows when it is made. ``benchmarks/check_pinned.py`` recomputes them all (and rewrites the store);
``tests/twin/episode/test_pinned_episodes.py`` recomputes two in CI."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

from twin.config_files import override
from twin.episode.config import EpisodeConfig

STORE = Path(__file__).resolve().parents[2] / "benchmarks" / "pinned_episodes.json"
FIELDS = ("targets", "found", "false_claims", "success", "progress", "path_length_m", "optimal_length_m", "mspl",
          "ppl", "decision_steps", "stop_reason", "sim_time_s")

PINNED: dict[str, EpisodeConfig] = {
    # 500 steps: the budget these were pinned at (the default is now 1000; a longer run adds nothing to check)
    **{f"finder-w{w}": override(EpisodeConfig(), {"world.seed": w, "task.max_decision_steps": 500})
       for w in range(4)},
    **{f"{m}-w0": override(EpisodeConfig(), {"task.seed": 1, "method.name": m, "task.max_decision_steps": 120})
       for m in ("oracle", "random_walk", "vlfm", "l3mvn", "cow")},
}


def outcome(row: Any) -> dict[str, Any]:
    """The compared fields of a row (floats as their exact repr, enums as their value)."""
    out: dict[str, Any] = {}
    for name in FIELDS:
        value = getattr(row, name)
        value = getattr(value, "value", value)
        out[name] = list(value) if isinstance(value, tuple) else (repr(value) if isinstance(value, float) else value)
    return out


def digest(outcomes: dict[str, dict[str, Any]]) -> str:
    return hashlib.sha256(json.dumps(outcomes, sort_keys=True).encode()).hexdigest()[:16]
