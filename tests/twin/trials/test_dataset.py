"""Episode datasets: the shipped files match the sampler, a dataset episode is the seeded episode,
a changed house is refused, and every malformed field is named."""

from __future__ import annotations

import copy
import dataclasses
import json
from pathlib import Path
from typing import Any

import pytest

from finder.errors import ConfigError
from twin.config_files import override
from twin.episode.config import EpisodeConfig
from twin.episode.scene import build_scene
from twin.trials.dataset import (
    DatasetFileError,
    dataset_from_dict,
    dataset_to_dict,
    load_dataset,
    make_dataset,
    save_dataset,
)
from worlds.io import world_digest

SHORT = override(EpisodeConfig(), {"task.max_decision_steps": 20, "robot.turtlebot.kinect.width_px": 80,
                                   "robot.turtlebot.kinect.height_px": 60})


@pytest.fixture(scope="module")
def small() -> dict[str, Any]:
    dataset, skipped = make_dataset("tiny", "semantic", {"val": 2, "test": 1})
    assert skipped == []
    return dataset_to_dict(dataset)


def test_round_trip_through_a_file(small: dict[str, Any], tmp_path: Path) -> None:
    dataset = dataset_from_dict(small)
    save_dataset(dataset, tmp_path / "d.json")
    assert load_dataset(tmp_path / "d.json") == dataset
    assert [e.world_seed for e in dataset.splits["val"]] == [0, 1]
    assert [e.world_seed for e in dataset.splits["test"]] == [10000]


@pytest.mark.parametrize("name", ["houses-v1-semantic", "houses-v1-shuffled"])
def test_shipped_datasets_hold_the_split_houses_and_match_the_sampler(name: str) -> None:
    dataset = load_dataset(name)
    assert dataset.layout == name.rsplit("-", 1)[1]
    assert len(dataset.splits["val"]) == 100 and len(dataset.splits["test"]) == 200
    assert all(e.world_seed < 10_000 for e in dataset.splits["val"])
    assert all(10_000 <= e.world_seed < 20_000 for e in dataset.splits["test"])
    first = dataset.splits["test"][0]
    scene = build_scene(dataset.configs("test", EpisodeConfig(), 1)[0])
    drawn = build_scene(override(EpisodeConfig(), {"world.seed": first.world_seed,
                                                   "world.generator.layout": dataset.layout}))
    assert (drawn.start, drawn.targets, world_digest(drawn.world)) == (first.start, first.targets, first.world_digest)
    assert scene.targets == drawn.targets


def test_the_furnished_dataset_holds_real_furniture_houses() -> None:
    """furnished-v1 is houses-v1's split seeds generated with the Sweet Home 3D catalogue: what a real
    detector runs on. Its digests are those of that furniture, so it is checked only where it is installed."""
    dataset = load_dataset("furnished-v1-semantic")
    assert dataset.assets == "sh3d" and len(dataset.splits["test"]) == 200
    config = dataset.configs("test", EpisodeConfig(), 1)[0]
    assert config.world.assets == "sh3d"
    from worlds.assets.catalog import load_catalog

    if not load_catalog("sh3d").has_real_assets:
        pytest.skip("the Debian package sweethome3d-furniture is not installed")
    assert build_scene(config).targets == dataset.splits["test"][0].targets


@pytest.mark.slow
def test_a_dataset_episode_is_the_seeded_episode_step_for_step(small: dict[str, Any]) -> None:
    from twin.episode.run import run_episode

    config = dataset_from_dict(small).configs("val", SHORT, 1, offset=1)[0]
    seeded = override(SHORT, {"world.seed": 1})
    assert config.episode_id == seeded.episode_id
    from_dataset, from_seed = run_episode(config), run_episode(seeded)
    assert dataclasses.replace(from_dataset, wall_time_s=0.0) == dataclasses.replace(from_seed, wall_time_s=0.0)


def test_a_house_the_generator_now_builds_differently_is_refused(small: dict[str, Any]) -> None:
    config = dataset_from_dict(small).configs("val", SHORT, 1)[0]
    with pytest.raises(ConfigError, match="not the one its episode dataset recorded"):
        build_scene(override(config, {"world.digest": "0" * 16}))
    with pytest.raises(ConfigError, match="not the one"):  # other assets or layout: another house
        build_scene(override(config, {"world.generator.layout": "shuffled"}))


def test_asking_beyond_a_split_is_an_error(small: dict[str, Any]) -> None:
    dataset = dataset_from_dict(small)
    with pytest.raises(ConfigError, match="holds 2 episodes"):
        dataset.episodes("val", 3)
    with pytest.raises(ConfigError, match="no split"):
        dataset_from_dict({**small, "splits": {"val": small["splits"]["val"]}}).episodes("test")


def _set(data: dict[str, Any], path: tuple[Any, ...], value: Any) -> dict[str, Any]:
    out = copy.deepcopy(data)
    node = out
    for key in path[:-1]:
        node = node[key]
    if value is _DROP:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return out


_DROP = object()
EP = ("splits", "val", 0)


@pytest.mark.parametrize(("path", "value", "field"), [
    (("format",), "finder-world", "format"),
    (("version",), 2, "version"),
    (("version",), True, "version"),
    (("name",), "", "name"),
    (("layout",), "gothic", "layout"),
    (("assets",), "auto", "assets"),
    (("splits",), {}, "splits"),
    (("splits", "train"), [], "splits.train"),
    (("splits", "val"), [], "splits.val"),
    ((*EP,), "w0", "splits.val[0]"),
    ((*EP, "world_seed"), 10_001, "splits.val[0].world_seed"),
    ((*EP, "world_seed"), True, "splits.val[0].world_seed"),
    ((*EP, "world_seed"), _DROP, "splits.val[0].world_seed"),
    ((*EP, "task_seed"), -1, "splits.val[0].task_seed"),
    ((*EP, "start"), [0.0, float("nan"), 0.0], "splits.val[0].start"),
    ((*EP, "start"), [0.0, 1e400, 0.0], "splits.val[0].start"),
    ((*EP, "start"), [0.0, 0.0], "splits.val[0].start"),
    ((*EP, "start"), [0.0, 10**400, 0.0], "splits.val[0].start"),
    ((*EP, "targets"), [], "splits.val[0].targets"),
    ((*EP, "targets"), ["tv", "tv"], "splits.val[0].targets"),
    ((*EP, "targets"), ["tv", 3], "splits.val[0].targets"),
    ((*EP, "world_digest"), "XYZ", "splits.val[0].world_digest"),
    (("splits", "val", 1), None, "splits.val[1]"),
])
def test_every_malformed_field_is_named(small: dict[str, Any], path: tuple[Any, ...], value: Any, field: str) -> None:
    with pytest.raises(DatasetFileError, match=field.replace("[", r"\[").replace("]", r"\]")):
        dataset_from_dict(_set(small, path, value), "d.json")


def test_a_repeated_episode_and_unreadable_files_are_errors(small: dict[str, Any], tmp_path: Path) -> None:
    twice = copy.deepcopy(small)
    twice["splits"]["val"][1] = twice["splits"]["val"][0]
    with pytest.raises(DatasetFileError, match="appears twice"):
        dataset_from_dict(twice)
    (tmp_path / "torn.json").write_text(json.dumps(small)[:-10])
    with pytest.raises(DatasetFileError, match="not JSON"):
        load_dataset(tmp_path / "torn.json")
    with pytest.raises(DatasetFileError, match="shipped datasets: furnished-v1-semantic, houses-v1-semantic"):
        load_dataset("houses-v0")
