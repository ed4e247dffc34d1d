from __future__ import annotations

import pytest

from worlds.assets.catalog import DEFAULT_FURNITURE_DIR, AssetCatalog, load_catalog, primitive_catalog
from worlds.geometry2d import overlap_depth
from worlds.model import World
from worlds.occupancy import object_footprint, reachable_rooms
from worlds.placement import Obstacles
from worlds.presets.lab import lab_world

PAPER_TARGETS = {"garbage bin", "fireplace", "laptop", "shoes", "backpack", "lamp", "umbrella"}


def _doorways_clear(world: World) -> bool:
    zones = Obstacles.of(world, 0.5).door_zones
    return not any(overlap_depth(object_footprint(o), z) > 1e-6 for o in world.objects if o.support_id is None
                   for z in zones)


def _catalogs() -> list[AssetCatalog]:
    return [primitive_catalog()] + ([load_catalog("sh3d")] if DEFAULT_FURNITURE_DIR.is_dir() else [])


@pytest.mark.parametrize("catalog", _catalogs(), ids=lambda c: "real" if c.has_real_assets else "primitive")
def test_lab_matches_the_paper_building(catalog: AssetCatalog) -> None:
    world = lab_world(catalog)  # validates: no overlaps, everything inside a room
    assert world.area_m2 == pytest.approx(121.5)
    assert {r.room_id for r in world.rooms} == {"lounge_area", "study_area", "fireplace_area"}
    assert {o.category for o in world.objects} >= PAPER_TARGETS
    assert len(world.objects) >= 40  # object dense
    assert all(reachable_rooms(world, 0.18).values())
    assert _doorways_clear(world)


@pytest.mark.slow
def test_generated_doorways_stay_clear(semantic_worlds: dict[int, World]) -> None:
    assert all(_doorways_clear(w) for w in semantic_worlds.values())


@pytest.mark.skipif(not DEFAULT_FURNITURE_DIR.is_dir(), reason="the lab file is built from the real models")
def test_the_shipped_lab_file_is_what_lab_py_builds() -> None:
    """``worlds/presets/lab.json`` is data episodes load; ``python -m worlds.presets.lab`` rewrites it."""
    from worlds.io import load_world
    from worlds.presets import preset_path

    assert load_world(preset_path("lab")) == lab_world(load_catalog("sh3d"))
