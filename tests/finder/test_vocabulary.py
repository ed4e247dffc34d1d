from __future__ import annotations

import pytest

from finder.errors import FinderError
from finder.vocabulary import CATEGORY_NAMES, VOCABULARY, canonical_name, category, from_coco_id, require_category


def test_synonyms_and_coco_labels_map_to_canonical_names() -> None:
    assert canonical_name("Couch") == "sofa"
    assert canonical_name("potted_plant") == "plant"
    assert canonical_name("trash can") == "garbage bin"
    assert canonical_name("Sneakers") == "shoes"
    assert canonical_name("tv monitor") == "tv"
    assert canonical_name("dining table") == "dining table"
    assert canonical_name("spaceship") is None


def test_coco_ids_follow_the_91_id_map() -> None:
    assert from_coco_id(62) == "chair"
    assert from_coco_id(63) == "sofa"
    assert from_coco_id(72) == "tv"
    assert from_coco_id(1) is None  # person: not a household object
    assert category("couch").coco_name == "couch"


def test_benchmark_and_paper_categories_are_present() -> None:
    hm3d = {"chair", "bed", "plant", "toilet", "tv", "sofa"}
    paper = {"garbage bin", "fireplace", "laptop", "shoes", "backpack", "lamp", "umbrella"}
    assert hm3d | paper <= set(CATEGORY_NAMES)
    assert {c.name for c in VOCABULARY if "hm3d" in c.sources} == hm3d
    assert {c.name for c in VOCABULARY if "paper" in c.sources} == paper


def test_names_and_synonyms_are_unambiguous() -> None:
    seen: dict[str, str] = {}
    for c in VOCABULARY:
        for alias in (c.name, *c.synonyms):
            key = alias.lower()
            assert seen.setdefault(key, c.name) == c.name, f"{alias!r} names two categories"


def test_unknown_label_is_a_user_facing_error_naming_it() -> None:
    with pytest.raises(FinderError, match="spaceship"):
        require_category("spaceship")
