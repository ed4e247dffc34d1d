from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from worlds.io import load_world, save_world, world_from_dict, world_from_json, world_to_dict
from worlds.model import World
from worlds.validation import WorldFileError


def test_save_load_round_trip_is_exact(semantic_worlds: dict[int, World], tmp_path: Path) -> None:
    for seed in (0, 1, 2):
        path = tmp_path / f"w{seed}.json"
        save_world(semantic_worlds[seed], path)
        loaded = load_world(path)
        assert loaded == semantic_worlds[seed]
        save_world(loaded, tmp_path / "again.json")
        assert (tmp_path / "again.json").read_text() == path.read_text()


def _doc(semantic_worlds: dict[int, World]) -> dict[str, Any]:
    return json.loads(json.dumps(world_to_dict(semantic_worlds[5])))


def test_synonym_categories_are_stored_canonical(semantic_worlds: dict[int, World]) -> None:
    doc = _doc(semantic_worlds)
    index = next(i for i, o in enumerate(doc["objects"]) if o["category"] == "sofa")
    doc["objects"][index]["category"] = "Couch"
    assert world_from_dict(doc).objects[index].category == "sofa"


def test_unknown_category(semantic_worlds: dict[int, World]) -> None:
    doc = _doc(semantic_worlds)
    doc["objects"][2]["category"] = "hovercraft"
    with pytest.raises(WorldFileError, match=r"objects\[2\]\.category.*hovercraft"):
        world_from_dict(doc)


def test_overlapping_objects(semantic_worlds: dict[int, World]) -> None:
    doc = _doc(semantic_worlds)
    floor = [i for i, o in enumerate(doc["objects"]) if o["support"] is None]
    a, b = floor[0], floor[1]
    doc["objects"][b]["pose"] = dict(doc["objects"][a]["pose"])
    doc["objects"][b]["room"] = doc["objects"][a]["room"]
    with pytest.raises(WorldFileError, match="overlaps"):
        world_from_dict(doc)


def test_object_outside_every_room(semantic_worlds: dict[int, World]) -> None:
    doc = _doc(semantic_worlds)
    doc["objects"][0]["pose"]["x_m"] = -50.0
    with pytest.raises(WorldFileError, match=r"objects\[0\]\.pose.*outside every room"):
        world_from_dict(doc)


def test_unknown_version(semantic_worlds: dict[int, World]) -> None:
    doc = _doc(semantic_worlds)
    doc["version"] = 99
    with pytest.raises(WorldFileError, match="version: unknown world file version 99"):
        world_from_dict(doc)


def test_malformed_json(tmp_path: Path) -> None:
    path = tmp_path / "bad.json"
    path.write_text('{"format": "finder-world", "version": 1,,}')
    with pytest.raises(WorldFileError, match="malformed JSON at line 1 column"):
        load_world(path)


def test_missing_and_mistyped_fields(semantic_worlds: dict[int, World]) -> None:
    doc = _doc(semantic_worlds)
    del doc["rooms"][1]["type"]
    with pytest.raises(WorldFileError, match=r"rooms\[1\]\.type: missing field"):
        world_from_dict(doc)
    doc = _doc(semantic_worlds)
    doc["objects"][3]["pose"]["yaw_rad"] = "north"
    with pytest.raises(WorldFileError, match=r"objects\[3\]\.pose\.yaw_rad: expected a number"):
        world_from_dict(doc)
    doc = _doc(semantic_worlds)
    doc["rooms"][0]["type"] = "ballroom"
    with pytest.raises(WorldFileError, match=r"rooms\[0\]\.type: unknown room type 'ballroom'"):
        world_from_dict(doc)
    with pytest.raises(WorldFileError, match="expected an object"):
        world_from_json("[1, 2]")


def test_unknown_door_wall_and_missing_file(semantic_worlds: dict[int, World], tmp_path: Path) -> None:
    doc = _doc(semantic_worlds)
    doc["doors"][0]["wall"] = "wall_999"
    with pytest.raises(WorldFileError, match=r"doors\[0\]\.wall: unknown wall 'wall_999'"):
        world_from_dict(doc)
    with pytest.raises(WorldFileError, match="cannot read world file"):
        load_world(tmp_path / "nope.json")


def test_object_in_the_wrong_room_and_door_off_its_wall(semantic_worlds: dict[int, World]) -> None:
    doc = _doc(semantic_worlds)
    index = next(i for i, o in enumerate(doc["objects"]) if o["room"] != doc["rooms"][1]["id"])
    doc["objects"][index]["room"] = doc["rooms"][1]["id"]
    with pytest.raises(WorldFileError, match=rf"objects\[{index}\]\.room: .* but its centre lies in"):
        world_from_dict(doc)
    doc = _doc(semantic_worlds)
    doc["doors"][0]["center"] = [doc["doors"][0]["center"][0] + 0.5, doc["doors"][0]["center"][1] + 0.5]
    with pytest.raises(WorldFileError, match=r"doors\[0\]\.center: .* does not fit on wall"):
        world_from_dict(doc)
