"""Recompute a pinned handful of episodes and compare their outcomes with the stored ones.

Run: .venv/bin/python benchmarks/check_pinned.py [--update] [--only NAME ...]

The pinned set (``PINNED``) is four Finder episodes (the episode benchmark's houses 0-3) and one
short episode of every other method family. Each outcome is the episode's row without its wall
time: success, what was found and falsely claimed, progress, path and optimal lengths, MSPL, PPL,
decision steps, stop reason and simulated time. The stored outcomes live in
``benchmarks/pinned_episodes.json`` with a digest over all of them; a change that moves any episode
shows here, field by field, when it is made. ``--update`` rewrites the file (say why in the commit).
Exit status 1 when an outcome differs.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path
from typing import Any

from threadpoolctl import threadpool_limits

from twin.config_files import override
from twin.episode.config import EpisodeConfig
from twin.episode.run import run_episode

STORE = Path(__file__).with_name("pinned_episodes.json")
FIELDS = ("targets", "found", "false_claims", "success", "progress", "path_length_m", "optimal_length_m", "mspl",
          "ppl", "decision_steps", "stop_reason", "sim_time_s")  # fmt: skip

PINNED: dict[str, EpisodeConfig] = {
    # 500 steps: the budget these were pinned at (the default is now 1000; a longer run adds nothing to check)
    **{f"finder-w{w}": override(EpisodeConfig(), {"world.seed": w, "task.max_decision_steps": 500})
       for w in range(4)},
    **{f"{m}-w0": override(EpisodeConfig(), {"task.seed": 1, "method.name": m, "task.max_decision_steps": 120})
       for m in ("oracle", "random_walk", "vlfm", "l3mvn", "cow")},
}  # fmt: skip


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


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--update", action="store_true", help="store the recomputed outcomes")
    parser.add_argument("--only", nargs="*", help="run these pinned names only")
    args = parser.parse_args()
    names = args.only or list(PINNED)
    stored: dict[str, Any] = json.loads(STORE.read_text()) if STORE.exists() else {"episodes": {}}
    now: dict[str, dict[str, Any]] = {}
    with threadpool_limits(limits=1):  # as the batch runner runs episodes
        for name in names:
            now[name] = outcome(run_episode(PINNED[name]))
            old = stored["episodes"].get(name)
            diff = [] if old is None else [k for k in FIELDS if old.get(k) != now[name][k]]
            state = "new" if old is None else ("same" if not diff else "DIFFERS in " + ", ".join(diff))
            print(f"{name:16s} {state}")
            for k in diff:
                print(f"    {k}: stored {old[k]!r}, now {now[name][k]!r}")
    changed = any(stored["episodes"].get(n) != o for n, o in now.items())
    if args.only is None:
        print(f"digest {digest(now)} (stored {stored.get('digest', 'none')})")
    if args.update:
        episodes = {**stored["episodes"], **now}
        STORE.write_text(json.dumps({"digest": digest(episodes), "episodes": episodes}, indent=1, sort_keys=True)
                         + "\n")  # fmt: skip
        print(f"wrote {STORE}")
        return 0
    return 1 if changed else 0


if __name__ == "__main__":
    sys.exit(main())
