"""A Habitat-like, versioned JSON episode dataset for multi-object search, with validation and splits.

File layout (``version`` 1)::

    {"format": "finder-mos-episodes", "version": 1, "name": "houses-v1",
     "episodes": [{"episode_id": "w3-e0", "split": "test",
                   "world": {"path": null, "seed": 3, "layout": "semantic"},
                   "start": {"x_m": 1.2, "y_m": -0.4, "yaw_rad": 0.5},
                   "targets": [{"category": "tv", "instances": [{"instance_id": "tv_0", "x_m": 4.0, "y_m": 2.1}]}],
                   "optimal_length_m": 9.73}]}

A world is named by a file path, or by a generator seed + layout (at least one of the two).
``optimal_length_m`` is ``l`` of MSPL, computed when the episode is generated.
"""

from __future__ import annotations

import json
import math
import zlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from twin.trials.errors import DatasetError
from twin.trials.execution import TrialTask

FORMAT = "finder-mos-episodes"
VERSION = 1
SPLITS = ("train", "val", "test")


@dataclass(frozen=True)
class WorldRef:
    path: str | None = None
    seed: int | None = None
    layout: str = "semantic"

    @property
    def key(self) -> str:
        """Identity used to keep all episodes of one world in the same split."""
        return f"path:{self.path}" if self.path is not None else f"seed:{self.seed}:{self.layout}"


@dataclass(frozen=True)
class StartPose:
    x_m: float
    y_m: float
    yaw_rad: float


@dataclass(frozen=True)
class TargetInstance:
    instance_id: str
    x_m: float
    y_m: float


@dataclass(frozen=True)
class Target:
    category: str
    instances: tuple[TargetInstance, ...]


@dataclass(frozen=True)
class Episode:
    episode_id: str
    world: WorldRef
    start: StartPose
    targets: tuple[Target, ...]
    optimal_length_m: float
    split: str = "train"

    @property
    def categories(self) -> tuple[str, ...]:
        return tuple(t.category for t in self.targets)


@dataclass(frozen=True)
class EpisodeDataset:
    name: str
    episodes: tuple[Episode, ...]
    version: int = VERSION

    def split(self, name: str) -> tuple[Episode, ...]:
        return tuple(e for e in self.episodes if e.split == name)


# ---------------------------------------------------------------- writing


def dataset_to_dict(dataset: EpisodeDataset) -> dict[str, Any]:
    def episode(e: Episode) -> dict[str, Any]:
        return {
            "episode_id": e.episode_id,
            "split": e.split,
            "world": {"path": e.world.path, "seed": e.world.seed, "layout": e.world.layout},
            "start": {"x_m": e.start.x_m, "y_m": e.start.y_m, "yaw_rad": e.start.yaw_rad},
            "targets": [
                {"category": t.category,
                 "instances": [{"instance_id": i.instance_id, "x_m": i.x_m, "y_m": i.y_m} for i in t.instances]}
                for t in e.targets
            ],
            "optimal_length_m": e.optimal_length_m,
        }

    return {"format": FORMAT, "version": dataset.version, "name": dataset.name,
            "episodes": [episode(e) for e in dataset.episodes]}


def save_dataset(dataset: EpisodeDataset, path: Path | str) -> None:
    validate_dataset(dataset)
    Path(path).write_text(json.dumps(dataset_to_dict(dataset), indent=1, allow_nan=False) + "\n", encoding="utf-8")


# ---------------------------------------------------------------- reading


class _Field:
    """A JSON value plus its dotted location, so every error names the offending field."""

    def __init__(self, value: Any, where: str) -> None:
        self.value = value
        self.where = where

    def get(self, key: str, kind: type | tuple[type, ...], *, optional: bool = False) -> Any:
        if not isinstance(self.value, dict):
            raise DatasetError(f"{self.where or 'dataset'} must be an object")
        where = f"{self.where}.{key}" if self.where else key
        if key not in self.value:
            if optional:
                return None
            raise DatasetError(f"{where} is missing")
        value = self.value[key]
        if value is None and optional:
            return None
        if isinstance(value, bool) and bool not in (kind if isinstance(kind, tuple) else (kind,)):
            raise DatasetError(f"{where} must be {_kind(kind)}, got a boolean")
        if not isinstance(value, kind):
            raise DatasetError(f"{where} must be {_kind(kind)}, got {type(value).__name__}")
        return value

    def number(self, key: str) -> float:
        value = float(self.get(key, (int, float)))
        if not math.isfinite(value):
            raise DatasetError(f"{self.where}.{key} must be finite")
        return value

    def items(self, key: str) -> list[_Field]:
        values = self.get(key, list)
        base = f"{self.where}.{key}" if self.where else key
        return [_Field(v, f"{base}[{i}]") for i, v in enumerate(values)]

    def child(self, key: str) -> _Field:
        return _Field(self.get(key, dict), f"{self.where}.{key}" if self.where else key)


def _kind(kind: type | tuple[type, ...]) -> str:
    kinds = kind if isinstance(kind, tuple) else (kind,)
    names = {int: "a number", float: "a number", str: "a string", list: "a list", dict: "an object", bool: "a boolean"}
    return " or ".join(dict.fromkeys(names.get(k, k.__name__) for k in kinds))


def _episode(f: _Field) -> Episode:
    w, s = f.child("world"), f.child("start")
    world = WorldRef(w.get("path", str, optional=True), w.get("seed", int, optional=True),
                     w.get("layout", str, optional=True) or "semantic")
    if world.path is None and world.seed is None:
        raise DatasetError(f"{w.where} needs a path or a seed")
    targets = tuple(
        Target(t.get("category", str), tuple(
            TargetInstance(i.get("instance_id", str), i.number("x_m"), i.number("y_m")) for i in t.items("instances")
        ))
        for t in f.items("targets")
    )
    return Episode(f.get("episode_id", str), world, StartPose(s.number("x_m"), s.number("y_m"), s.number("yaw_rad")),
                   targets, f.number("optimal_length_m"), f.get("split", str))


def dataset_from_dict(data: Any) -> EpisodeDataset:
    top = _Field(data, "")
    if top.get("format", str) != FORMAT:
        raise DatasetError(f"format must be {FORMAT!r}, got {top.value['format']!r}")
    version = top.get("version", int)
    if version != VERSION:
        raise DatasetError(f"version {version} is not supported (this reader knows version {VERSION})")
    dataset = EpisodeDataset(top.get("name", str), tuple(_episode(e) for e in top.items("episodes")), version)
    validate_dataset(dataset)
    return dataset


def load_dataset(path: Path | str) -> EpisodeDataset:
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise DatasetError(f"{path}: not valid JSON ({exc})") from exc
    return dataset_from_dict(data)


def validate_dataset(dataset: EpisodeDataset) -> None:
    """Semantic checks the JSON types cannot express; each error names the episode field."""
    seen: set[str] = set()
    for n, e in enumerate(dataset.episodes):
        where = f"episodes[{n}]"
        if not e.episode_id or e.episode_id in seen:
            raise DatasetError(f"{where}.episode_id {e.episode_id!r} is empty or duplicated")
        seen.add(e.episode_id)
        if e.split not in SPLITS:
            raise DatasetError(f"{where}.split must be one of {SPLITS}, got {e.split!r}")
        if not e.targets:
            raise DatasetError(f"{where}.targets must not be empty")
        categories = [t.category for t in e.targets]
        if len(set(categories)) != len(categories):
            raise DatasetError(f"{where}.targets repeats a category: {categories}")
        for k, t in enumerate(e.targets):
            if not t.instances:
                raise DatasetError(f"{where}.targets[{k}].instances must not be empty")
        if not (math.isfinite(e.optimal_length_m) and e.optimal_length_m >= 0):
            raise DatasetError(f"{where}.optimal_length_m must be finite and >= 0, got {e.optimal_length_m}")


# ---------------------------------------------------------------- splits and tasks


def assign_splits(
    episodes: Sequence[Episode], fractions: Mapping[str, float], seed: int, *, by_world: bool = True
) -> tuple[Episode, ...]:
    """Deterministic split labels. ``by_world`` keeps every episode of a world in one split, so a test split
    holds out whole worlds (Habitat's scene-level split); otherwise episodes are split individually."""
    if set(fractions) - set(SPLITS) or not math.isclose(sum(fractions.values()), 1.0) or min(fractions.values()) < 0:
        raise DatasetError(f"split fractions must be >= 0 over {SPLITS} and sum to 1, got {dict(fractions)}")
    groups = sorted({e.world.key if by_world else e.episode_id for e in episodes})
    order = np.random.default_rng(seed).permutation(len(groups))
    names = list(fractions)
    bounds = np.round(np.cumsum([fractions[n] for n in names]) * len(groups)).astype(int)
    label: dict[str, str] = {}
    for rank, index in enumerate(order):
        label[groups[index]] = names[int(np.searchsorted(bounds, rank, side="right"))]
    return tuple(replace(e, split=label[e.world.key if by_world else e.episode_id]) for e in episodes)


def episode_tasks(episodes: Sequence[Episode], methods: Sequence[str], base_seed: int = 0) -> list[TrialTask]:
    """One task per (episode, method); the seed depends only on (base_seed, episode id), so every method sees
    the same randomness on the same episode."""
    return [
        TrialTask(e.episode_id, m, seed=(base_seed * 1_000_003 + zlib.crc32(e.episode_id.encode())) % 2**31,
                  num_targets=len(e.targets), payload=e)
        for e in episodes for m in methods
    ]
