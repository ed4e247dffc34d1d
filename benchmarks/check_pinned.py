"""Recompute a pinned handful of episodes and compare their outcomes with the stored ones.

Run: .venv/bin/python benchmarks/check_pinned.py [--update] [--only NAME ...]

The pinned set (``twin.episode.pinned.PINNED``) is four Finder episodes (the episode benchmark's houses 0-3) and one
short episode of every other method family. Each outcome is the episode's row without its wall
time: success, what was found and falsely claimed, progress, path and optimal lengths, MSPL, PPL,
decision steps, stop reason and simulated time. The stored outcomes live in
``benchmarks/pinned_episodes.json`` with a digest over all of them; a change that moves any episode
shows here, field by field, when it is made. ``--update`` rewrites the file (say why in the commit).
Exit status 1 when an outcome differs.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from threadpoolctl import threadpool_limits

from twin.episode.pinned import FIELDS, PINNED, STORE, digest, outcome
from twin.episode.run import run_episode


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
                         + "\n")
        print(f"wrote {STORE}")
        return 0
    return 1 if changed else 0


if __name__ == "__main__":
    sys.exit(main())
