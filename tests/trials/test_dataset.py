"""Episode dataset: JSON round trip, field-naming validation errors, deterministic splits, task seeds."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from twin.trials.dataset import (
    Episode,
    EpisodeDataset,
    StartPose,
    Target,
    TargetInstance,
    WorldRef,
    assign_splits,
    dataset_from_dict,
    dataset_to_dict,
    episode_tasks,
    load_dataset,
    save_dataset,
)
from twin.trials.errors import DatasetError


def episode(n: int, world_seed: int = 0, split: str = "train") -> Episode:
    return Episode(
        f"w{world_seed}-e{n}", WorldRef(seed=world_seed), StartPose(1.0, -0.5, 0.25),
        (Target("tv", (TargetInstance("tv_0", 3.0, 2.0), TargetInstance("tv_1", -2.0, 1.0))),
         Target("bed", (TargetInstance("bed_0", 5.0, 5.0),))),
        12.5, split,
    )


def dataset(n_worlds: int = 2, per_world: int = 2) -> EpisodeDataset:
    return EpisodeDataset("toy", tuple(episode(n, w) for w in range(n_worlds) for n in range(per_world)))


def test_save_load_round_trip(tmp_path: Path) -> None:
    data = EpisodeDataset("toy", (*dataset().episodes, Episode(
        "file-e0", WorldRef(path="worlds/presets/flat.json", layout="preset"), StartPose(0.0, 0.0, 0.0),
        (Target("sofa", (TargetInstance("s", 1.5, 0.0),)),), 1.5, "test")))
    path = tmp_path / "episodes.json"
    save_dataset(data, path)
    assert load_dataset(path) == data
    assert json.loads(path.read_text())["version"] == 1


def _broken(mutate: Any) -> dict[str, Any]:
    raw = dataset_to_dict(dataset())
    mutate(raw)
    return raw


@pytest.mark.parametrize(("mutate", "field"), [
    (lambda d: d["episodes"][1]["start"].pop("x_m"), r"episodes\[1\]\.start\.x_m is missing"),
    (lambda d: d["episodes"][0]["targets"][1]["instances"][0].update(y_m="far"),
     r"episodes\[0\]\.targets\[1\]\.instances\[0\]\.y_m must be a number"),
    (lambda d: d["episodes"][2].update(split="holdout"), r"episodes\[2\]\.split"),
    (lambda d: d["episodes"][3]["world"].update(seed=None), r"episodes\[3\]\.world needs a path or a seed"),
    (lambda d: d["episodes"][1].update(episode_id="w0-e0"), r"episodes\[1\]\.episode_id"),
    (lambda d: d["episodes"][0]["targets"][0].update(instances=[]), r"episodes\[0\]\.targets\[0\]\.instances"),
    (lambda d: d["episodes"][0].update(optimal_length_m=True), r"episodes\[0\]\.optimal_length_m"),
    (lambda d: d.update(version=99), "version 99"),
    (lambda d: d.update(format="habitat"), "format"),
])
def test_validation_errors_name_the_field(mutate: Any, field: str) -> None:
    with pytest.raises(DatasetError, match=field):
        dataset_from_dict(_broken(mutate))


def test_invalid_json_is_a_dataset_error(tmp_path: Path) -> None:
    path = tmp_path / "bad.json"
    path.write_text("{not json")
    with pytest.raises(DatasetError, match="not valid JSON"):
        load_dataset(path)


def test_splits_are_deterministic_and_keep_worlds_together() -> None:
    episodes = dataset(n_worlds=10, per_world=3).episodes
    fractions = {"train": 0.6, "val": 0.2, "test": 0.2}
    a = assign_splits(episodes, fractions, seed=4)
    assert a == assign_splits(episodes, fractions, seed=4)
    by_world: dict[str, set[str]] = {}
    for e in a:
        by_world.setdefault(e.world.key, set()).add(e.split)
    assert all(len(s) == 1 for s in by_world.values())
    counts = {name: sum(1 for s in by_world.values() if s == {name}) for name in fractions}
    assert counts == {"train": 6, "val": 2, "test": 2}
    assert assign_splits(episodes, fractions, seed=5) != a  # another seed holds out other worlds
    per_episode = assign_splits(episodes, {"train": 0.5, "test": 0.5}, seed=0, by_world=False)
    assert sum(e.split == "test" for e in per_episode) == 15
    with pytest.raises(DatasetError, match="sum to 1"):
        assign_splits(episodes, {"train": 0.5}, seed=0)


def test_episode_tasks_share_the_seed_across_methods() -> None:
    tasks = episode_tasks(dataset().episodes, ["finder", "vlfm"], base_seed=1)
    assert len(tasks) == 8 and tasks[0].seed == tasks[1].seed != tasks[2].seed
    assert tasks[0].num_targets == 2 and isinstance(tasks[0].payload, Episode)
    assert episode_tasks(dataset().episodes, ["finder"], base_seed=1)[0].seed == tasks[0].seed
