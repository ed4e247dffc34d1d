"""Episode datasets: the fixed episodes of a benchmark, so results compare across versions and machines.

A dataset file (JSON, ``format: finder-episodes``, ``version: 1``) names its furnishing layout and,
per split, a list of episodes. Each episode is a generated house (``world_seed``), the episode seed
(``task_seed``: sensor noise, detector and method streams), the start pose and the targets, and the
digest of the house as generated when the dataset was made (``worlds.io.world_digest``). Running an
episode checks the digest: a house the generator now builds differently is an error, never a silently
different benchmark.

An episode may instead name a world file (``world_file``, relative to the dataset file's folder; e.g. your
building from ``finder world --from-ros-map``): its ``world_seed`` then only seeds the episode's streams,
and its digest is that of the file. ``make_world_dataset`` (``finder dataset --make NAME --world DIR``)
draws such episodes.

The shipped datasets live in ``worlds/episodes/`` (``houses-v1-semantic``, ``houses-v1-shuffled``):
``val`` holds the first 100 val houses that can hold an episode (0-99 semantic, 0-102 shuffled; tune
here), ``test`` the first 200 test houses (10000-10199 and 10000-10214; report here, never
tune); a house that cannot hold three reachable targets is skipped. ``make_dataset`` draws the
episodes with the twin's own sampler, so a dataset episode is the episode its seeds draw, step for step.
"""

from __future__ import annotations

import dataclasses
import json
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from finder.errors import ConfigError, parse_strict_json, read_bounded, short_repr
from finder.numbers import finite_number
from finder.types import Pose2D
from finder.vocabulary import canonical_name
from twin.config_files import override
from twin.trials.splits import SPLITS
from worlds.limits import MAX_ABS_YAW_RAD, MAX_COORD_M

if TYPE_CHECKING:
    from twin.episode.config import EpisodeConfig

DATASET_FORMAT = "finder-episodes"
DATASET_VERSION = 1
SHIPPED_DIR = Path(__file__).resolve().parents[2] / "worlds" / "episodes"
MAX_EPISODES = 100_000  # per split: a bound on what a file may ask us to hold
MAX_FILE_BYTES = 64 * 1024 * 1024  # 100000 episodes in each of three splits take about 50 MB
MAX_NAME_CHARS = 200
MAX_TARGETS = 16
MAX_PATH_CHARS = 500
MAX_INT_DIGITS = 40  # seeds are below 2^32: a longer integer literal is refused while parsing
LAYOUTS = ("semantic", "shuffled")
DATASET_ASSETS = ("primitive", "sh3d")  # "auto" would name whatever a machine has installed


class DatasetFileError(ConfigError):
    """An episode dataset file is unreadable or malformed; the message names the field."""


@dataclass(frozen=True)
class DatasetEpisode:
    world_seed: int
    task_seed: int
    start: Pose2D
    targets: tuple[str, ...]
    world_digest: str
    world_file: str | None = None  # a world file (relative to the dataset's folder) instead of the generated house


@dataclass(frozen=True)
class EpisodeDataset:
    name: str
    layout: str
    splits: Mapping[str, tuple[DatasetEpisode, ...]]
    root: Path | None = field(default=None, compare=False)  # the folder world files are relative to
    assets: str = "primitive"  # the furniture its houses were generated with (their digests depend on it)

    def episodes(self, split: str, count: int | None = None, offset: int = 0) -> tuple[DatasetEpisode, ...]:
        """Episodes ``offset .. offset + count - 1`` of ``split`` (all from ``offset`` when ``count`` is None)."""
        if split not in self.splits:
            raise ConfigError(f"dataset {self.name!r} has no split {split!r}; splits: {', '.join(self.splits)}")
        episodes = self.splits[split]
        end = len(episodes) if count is None else offset + count
        if offset < 0 or end > len(episodes) or end <= offset:
            raise ConfigError(f"dataset {self.name!r} split {split!r} holds {len(episodes)} episodes; "
                              f"asked for {count} from {offset}")
        return episodes[offset:end]

    def configs(self, split: str, base: EpisodeConfig, count: int | None = None, offset: int = 0,
                ) -> list[EpisodeConfig]:
        """``base`` set to each episode: house (or world file), layout, recorded digest, seed, start and targets;
        a generated house also gets the dataset's furniture (its digest depends on it), a world file keeps
        ``base``'s."""
        root = self.root or Path.cwd()
        configs = []
        for e in self.episodes(split, count, offset):
            world_file = None if e.world_file is None else str((root / e.world_file).resolve())
            assets = {"world.assets": self.assets} if world_file is None else {}
            configs.append(override(base, {
                "world.seed": e.world_seed, "world.generator.layout": self.layout, **assets, "world.file": world_file,
                "world.preset": None, "world.digest": e.world_digest, "task.seed": e.task_seed, "task.start": e.start,
                "task.targets": e.targets, "task.n_targets": len(e.targets)}))
        return configs


def make_dataset(name: str, layout: str, split_sizes: Mapping[str, int], n_targets: int = 3,
                 base: EpisodeConfig | None = None) -> tuple[EpisodeDataset, list[str]]:
    """Draw ``split_sizes[split]`` episodes per split from the split's seeds in order (task seed 0), with
    the twin's sampler; houses that cannot hold an episode (too few reachable targets) are skipped and
    reported in the second value."""
    from twin.episode.config import EpisodeConfig
    from twin.episode.scene import build_scene
    from worlds.io import world_digest

    if layout not in LAYOUTS:
        raise ConfigError(f"layout must be one of {LAYOUTS}, got {layout!r}")
    base = override(base or EpisodeConfig(), {"world.generator.layout": layout, "task.n_targets": n_targets,
                                              "evaluation.compute_optimal": False})
    splits: dict[str, tuple[DatasetEpisode, ...]] = {}
    skipped: list[str] = []
    for split, size in split_sizes.items():
        if split not in SPLITS:
            raise ConfigError(f"unknown split {split!r}; splits: {', '.join(SPLITS)}")
        episodes: list[DatasetEpisode] = []
        for seed in SPLITS[split]:
            if len(episodes) == size:
                break
            try:
                scene = build_scene(override(base, {"world.seed": seed}))
            except ConfigError as error:
                skipped.append(f"{split} house {seed}: {error}")
                continue
            episodes.append(DatasetEpisode(seed, 0, scene.start, scene.targets, world_digest(scene.world)))
        splits[split] = tuple(episodes)
    return EpisodeDataset(name, layout, splits, assets=base.world.assets), skipped


def make_world_dataset(name: str, files: Sequence[Path], split: str, episodes_per_world: int, out_dir: Path,
                       n_targets: int = 3, base: EpisodeConfig | None = None,
                       ) -> tuple[EpisodeDataset, list[str]]:
    """``episodes_per_world`` episodes (task seeds 0 ..) in each world file, all in ``split``; the files are
    recorded relative to ``out_dir`` (where the dataset will be saved). Episodes a world cannot hold are skipped
    and reported."""
    from twin.episode.config import EpisodeConfig
    from twin.episode.scene import build_scene
    from worlds.io import world_digest

    if split not in SPLITS:
        raise ConfigError(f"unknown split {split!r}; splits: {', '.join(SPLITS)}")
    base = override(base or EpisodeConfig(), {"task.n_targets": n_targets, "evaluation.compute_optimal": False})
    episodes: list[DatasetEpisode] = []
    skipped: list[str] = []
    for file in files:
        relative = os.path.relpath(Path(file).resolve(), out_dir.resolve())
        for task_seed in range(episodes_per_world):
            try:
                scene = build_scene(override(base, {"world.file": str(file), "task.seed": task_seed}))
            except ConfigError as error:
                skipped.append(f"{Path(file).name} episode {task_seed}: {error}")
                continue
            episodes.append(DatasetEpisode(0, task_seed, scene.start, scene.targets, world_digest(scene.world),
                                           relative))
    if not episodes:
        raise ConfigError("no episode could be drawn in these worlds: " + "; ".join(skipped[:3]))
    return EpisodeDataset(name, "semantic", {split: tuple(episodes)}, out_dir), skipped


def dataset_to_dict(dataset: EpisodeDataset) -> dict[str, Any]:
    return {
        "format": DATASET_FORMAT, "version": DATASET_VERSION, "name": dataset.name, "layout": dataset.layout,
        **({} if dataset.assets == "primitive" else {"assets": dataset.assets}),
        "splits": {split: [{"world_seed": e.world_seed, "task_seed": e.task_seed,
                            "start": [e.start.x_m, e.start.y_m, e.start.yaw_rad],
                            "targets": list(e.targets), "world_digest": e.world_digest,
                            **({} if e.world_file is None else {"world_file": e.world_file})} for e in episodes]
                   for split, episodes in dataset.splits.items()},
    }


def save_dataset(dataset: EpisodeDataset, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(dataset_to_dict(dataset), indent=1) + "\n", encoding="utf-8")


def resolve_dataset_path(name_or_path: str | Path) -> Path:
    """A path as given, or the name of a shipped dataset (``houses-v1-semantic``)."""
    path = Path(name_or_path)
    try:
        if path.suffix == ".json" or path.exists():
            return path
        shipped = SHIPPED_DIR / f"{name_or_path}.json"
        if shipped.exists():
            return shipped
    except (OSError, ValueError) as error:  # a name too long for the file system, a NUL byte
        raise DatasetFileError(f"no dataset file {short_repr(str(name_or_path))}: {error}") from error
    names = sorted(p.stem for p in SHIPPED_DIR.glob("*.json"))
    raise DatasetFileError(f"no dataset file {short_repr(str(name_or_path))}; shipped datasets: {', '.join(names)}")


def load_dataset(name_or_path: str | Path) -> EpisodeDataset:
    path = resolve_dataset_path(name_or_path)
    raw = read_bounded(path, MAX_FILE_BYTES, DatasetFileError, "dataset file")
    return dataclasses.replace(dataset_from_json(raw, str(path)), root=path.resolve().parent)


def dataset_from_json(raw: bytes | str, source: str = "<string>") -> EpisodeDataset:
    """Parse and check the text of a dataset file (strict JSON: NaN and Infinity are refused)."""
    data = parse_strict_json(raw, source, DatasetFileError, "dataset file", MAX_FILE_BYTES, MAX_INT_DIGITS)
    return dataset_from_dict(data, source)


def dataset_from_dict(data: Any, source: str = "<dict>") -> EpisodeDataset:
    def fail(field: str, message: str) -> DatasetFileError:
        return DatasetFileError(f"{source}: {field}: {message}")

    if not isinstance(data, dict):
        raise fail("(top)", f"expected an object, got {type(data).__name__}")
    if data.get("format") != DATASET_FORMAT:
        raise fail("format", f"expected {DATASET_FORMAT!r}, got {short_repr(data.get('format'))}")
    if type(data.get("version")) is not int or data.get("version") != DATASET_VERSION:
        raise fail("version", f"this build reads version {DATASET_VERSION}, got {short_repr(data.get('version'))}")
    name, layout, splits = data.get("name"), data.get("layout"), data.get("splits")
    if not isinstance(name, str) or not name or len(name) > MAX_NAME_CHARS:
        raise fail("name", f"expected a non-empty string of at most {MAX_NAME_CHARS} characters")
    if not isinstance(layout, str) or layout not in LAYOUTS:
        raise fail("layout", f"expected one of {LAYOUTS}, got {short_repr(layout)}")
    if not isinstance(splits, dict) or not splits:
        raise fail("splits", "expected an object of split name -> episode list")
    assets = data.get("assets", "primitive")
    if assets not in DATASET_ASSETS:
        raise fail("assets", f"expected one of {DATASET_ASSETS}, got {short_repr(assets)}")
    parsed: dict[str, tuple[DatasetEpisode, ...]] = {}
    for split, episodes in splits.items():
        if not isinstance(split, str) or split not in SPLITS:
            shown = split[:60] if isinstance(split, str) else short_repr(split)
            raise fail(f"splits.{shown}", f"unknown split; splits: {', '.join(SPLITS)}")
        if not isinstance(episodes, list) or not 0 < len(episodes) <= MAX_EPISODES:
            raise fail(f"splits.{split}", f"expected a list of 1..{MAX_EPISODES} episodes")
        parsed[split] = tuple(_episode(e, split, f"splits.{split}[{i}]", fail) for i, e in enumerate(episodes))
        seen = [(e.world_file, e.world_seed, e.task_seed) for e in parsed[split]]
        if len(set(seen)) != len(seen):
            raise fail(f"splits.{split}", "an episode (world_file, world_seed, task_seed) appears twice")
        ids = [(Path(e.world_file).stem if e.world_file else e.world_seed, e.task_seed, len(e.targets))
               for e in parsed[split]]  # what names an episode (EpisodeConfig.episode_id)
        if len(set(ids)) != len(ids):
            raise fail(f"splits.{split}", "two episodes would share an id: world files of the same name with the "
                                          "same task_seed; rename one or give another task_seed")
    return EpisodeDataset(name, layout, parsed, assets=assets)


def _episode(raw: Any, split: str, field: str, fail: Any) -> DatasetEpisode:
    if not isinstance(raw, dict):
        raise fail(field, "expected an object")
    seed, task_seed, world_file = raw.get("world_seed"), raw.get("task_seed"), raw.get("world_file")
    seeds = SPLITS[split]
    if world_file is not None and not (isinstance(world_file, str) and 0 < len(world_file) <= MAX_PATH_CHARS
                                       and "\x00" not in world_file):
        raise fail(f"{field}.world_file", f"expected a path of at most {MAX_PATH_CHARS} characters, "
                                          f"got {short_repr(world_file)}")
    if world_file is not None:  # the seed only seeds the streams
        if not isinstance(seed, int) or isinstance(seed, bool) or not 0 <= seed < 2**32:
            raise fail(f"{field}.world_seed", f"expected an integer in [0, 2^32), got {short_repr(seed)}")
    elif not isinstance(seed, int) or isinstance(seed, bool) or seed not in seeds:
        raise fail(f"{field}.world_seed", f"expected an integer seed of split {split!r} "
                                          f"({seeds.start}-{seeds.stop - 1}), got {short_repr(seed)}")
    if not isinstance(task_seed, int) or isinstance(task_seed, bool) or not 0 <= task_seed < 2**32:
        raise fail(f"{field}.task_seed", f"expected an integer in [0, 2^32), got {short_repr(task_seed)}")
    start = raw.get("start")
    if not (isinstance(start, list) and len(start) == 3
            and all(finite_number(v, -MAX_COORD_M, MAX_COORD_M) is not None for v in start[:2])
            and finite_number(start[2], -MAX_ABS_YAW_RAD, MAX_ABS_YAW_RAD) is not None):
        raise fail(f"{field}.start", f"expected [x_m, y_m, yaw_rad] of finite numbers (x, y within "
                                     f"+-{MAX_COORD_M:g} m), got {short_repr(start)}")
    targets = raw.get("targets")
    if not (isinstance(targets, list) and 0 < len(targets) <= MAX_TARGETS
            and all(isinstance(t, str) and canonical_name(t) is not None for t in targets)
            and len(set(targets)) == len(targets)):
        raise fail(f"{field}.targets",
                   f"expected 1-{MAX_TARGETS} distinct category names (finder.vocabulary), got {short_repr(targets)}")
    digest = raw.get("world_digest")
    if not (isinstance(digest, str) and len(digest) == 16 and all(c in "0123456789abcdef" for c in digest)):
        raise fail(f"{field}.world_digest", f"expected 16 lowercase hex digits, got {short_repr(digest)}")
    return DatasetEpisode(seed, task_seed, Pose2D(*(float(v) for v in start)), tuple(targets), digest, world_file)
