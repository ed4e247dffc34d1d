"""Fixed splits of the generated houses, so that a method is tuned on one set and reported on another.

``val`` holds world seeds 0-9999: every figure this project tuned against (the baselines' houses 0-29,
the episode benchmark's 0-3, the pinned episodes, the point-goal trials) lies there. ``test``
holds seeds 10000-19999: run it to report, never to choose a parameter. A split's episodes are
its first N seeds, one episode (task seed 0) per house, so results compare across versions and
machines by episode id.
"""

from __future__ import annotations

from typing import Literal

from finder.errors import ConfigError

Split = Literal["val", "test"]
SPLITS: dict[str, range] = {"val": range(0, 10_000), "test": range(10_000, 20_000)}


def split_seeds(split: str, episodes: int, offset: int = 0) -> range:
    """World seeds ``offset .. offset + episodes - 1`` of ``split``; beyond the split is an error."""
    if split not in SPLITS:
        raise ConfigError(f"unknown split {split!r}; splits: {', '.join(SPLITS)}")
    seeds = SPLITS[split]
    if offset < 0 or episodes < 1 or offset + episodes > len(seeds):
        raise ConfigError(f"split {split!r} has {len(seeds)} houses; asked for {episodes} from {offset}")
    return seeds[offset : offset + episodes]
