"""Asset library: catalogue parsing, conversion and cache on a tiny synthetic catalogue."""

from __future__ import annotations

import multiprocessing
import zipfile
from pathlib import Path

import numpy as np
import pytest
import trimesh

from finder.errors import ConfigError
from finder.vocabulary import CATEGORY_NAMES
from worlds.assets.cache import AssetCache, AssetCacheConfig, read_attribution
from worlds.assets.catalog import DEFAULT_FURNITURE_DIR, load_catalog
from worlds.assets.manifest import read_manifest
from worlds.assets.primitives import primitive_specs
from worlds.assets.sh3d import read_catalogue, read_furniture_dir, read_properties

PROPS = """# a comment
id=Test#Catalogue
license=Public domain
name#1=Bedside table
id#1=Test#nightstand
category#1=Bedroom
width#1=60
depth#1=40
height#1=90
dropOnTopElevation#1=55
model#1=/test/box/box.obj
creator#1=J\\u00f6rg \\
  Doe
name#2=Table
id#2=Test#hugeTable
width#2=900
depth#2=300
height#2=75
model#2=/test/box/box.obj
name#3=Door
id#3=Test#door
width#3=90
depth#3=10
height#3=200
doorOrWindow#3=true
model#3=/test/box/box.obj
"""

# A 2 (x) by 1 (y, up) by 4 (z, front) box, Y-up: bottom half blue, top half red.
OBJ = """mtllib box.mtl
v 0 0 0
v 2 0 0
v 2 0 4
v 0 0 4
v 0 0.5 0
v 2 0.5 0
v 2 0.5 4
v 0 0.5 4
v 0 1 0
v 2 1 0
v 2 1 4
v 0 1 4
usemtl blue
f 1 2 6
f 1 6 5
f 4 3 7
usemtl red
f 5 6 10
f 5 10 9
f 8 7 11
f 8 11 12
"""
MTL = "newmtl blue\nKd 0 0 1\nnewmtl red\nKd 1 0 0\n"


@pytest.fixture()
def furniture_dir(tmp_path: Path) -> Path:
    folder = tmp_path / "furniture"
    folder.mkdir()
    with zipfile.ZipFile(folder / "Test-CC-0.sh3f", "w") as z:
        z.writestr("PluginFurnitureCatalog.properties", PROPS.encode("iso-8859-1"))
        z.writestr("test/box/box.obj", OBJ)
        z.writestr("test/box/box.mtl", MTL)
    return folder


def test_properties_parser_handles_escapes_and_continuations() -> None:
    props = read_properties("a=1\n! bang comment\nb : two words\nc=x\\\n   y\nd=\\u00e9t\\u00e9\n")
    assert props == {"a": "1", "b": "two words", "c": "xy", "d": "été"}


def test_catalogue_entries_map_to_vocabulary_and_drop_implausible(furniture_dir: Path) -> None:
    header, entries = read_catalogue(furniture_dir / "Test-CC-0.sh3f")
    assert header["license"] == "Public domain" and len(entries) == 3
    (spec,) = read_furniture_dir(furniture_dir)  # the 9 m table and the door are dropped
    assert spec.category == "nightstand" and spec.size_m == (0.6, 0.4, 0.9)
    assert spec.drop_on_top_m == 0.55 and spec.creator == "Jörg Doe" and spec.license == "Public domain"
    assert spec.asset_id == "sh3d:Test-CC-0:Test#nightstand"


def test_conversion_is_z_up_metres_split_by_colour(furniture_dir: Path, tmp_path: Path) -> None:
    (spec,) = read_furniture_dir(furniture_dir)
    cache = AssetCache(AssetCacheConfig(cache_dir=tmp_path / "cache", furniture_dir=furniture_dir))
    asset = cache.get(spec)
    colours = sorted(p.rgba for p in asset.parts)
    assert colours == [(0.0, 0.0, 1.0, 1.0), (1.0, 0.0, 0.0, 1.0)]
    meshes = {p.rgba: trimesh.load(p.mesh_path, force="mesh") for p in asset.parts}
    red, blue = meshes[(1.0, 0.0, 0.0, 1.0)], meshes[(0.0, 0.0, 1.0, 1.0)]
    assert isinstance(red, trimesh.Trimesh) and isinstance(blue, trimesh.Trimesh)
    both = np.concatenate([red.vertices, blue.vertices])
    assert np.allclose(both.min(axis=0), [-0.3, -0.2, 0.0]) and np.allclose(both.max(axis=0), [0.3, 0.2, 0.9])
    assert red.vertices[:, 2].min() == pytest.approx(0.45)  # the top half (old +y) is up
    # The OBJ's front face (z = 4) is blue-and-red at old z max: it now lies at y = -0.2 (front = -y).
    assert np.isclose(blue.vertices[:, 1].min(), -0.2)


def test_cache_reuses_conversions_and_writes_attribution(furniture_dir: Path, tmp_path: Path) -> None:
    (spec,) = read_furniture_dir(furniture_dir)
    cache = AssetCache(AssetCacheConfig(cache_dir=tmp_path / "cache", furniture_dir=furniture_dir))
    first = cache.get(spec)
    stamp = first.parts[0].mesh_path.stat().st_mtime_ns
    assert cache.get(spec) == first and first.parts[0].mesh_path.stat().st_mtime_ns == stamp
    assert read_manifest(cache.asset_dir(spec) / "asset.json") == first
    credits = read_attribution(tmp_path / "cache")
    assert credits[spec.asset_id]["creator"] == "Jörg Doe"
    assert "Jörg Doe - Public domain [Test-CC-0]" in (tmp_path / "cache" / "ATTRIBUTION.txt").read_text()
    assert str(tmp_path / "cache") in str(cache.asset_dir(spec))


def test_primitive_library_covers_the_vocabulary_with_real_world_sizes() -> None:
    specs = {s.category: s for s in primitive_specs()}
    assert set(specs) == set(CATEGORY_NAMES)
    assert specs["bed"].size_m[1] > 1.8 and specs["cup"].size_m[2] < 0.2
    assert specs["dining table"].drop_on_top_m == 0.75 and specs["lamp"].drop_on_top_m is None


def test_catalog_falls_back_without_the_package(tmp_path: Path) -> None:
    empty = tmp_path / "none"
    catalog = load_catalog("auto", empty)
    assert not catalog.has_real_assets
    assert {s.category for s in catalog.specs} == set(CATEGORY_NAMES)
    with pytest.raises(ConfigError, match="sweethome3d-furniture"):
        load_catalog("sh3d", empty)
    with pytest.raises(ConfigError, match="asset source"):
        load_catalog("blender")  # type: ignore[arg-type]


@pytest.mark.skipif(not DEFAULT_FURNITURE_DIR.is_dir(), reason="sweethome3d-furniture not installed")
def test_real_catalogue_has_every_paper_target() -> None:
    catalog = load_catalog("sh3d")
    real = {s.category for s in catalog.specs if s.source == "sh3d"}
    paper = {"garbage bin", "fireplace", "laptop", "shoes", "backpack", "lamp", "umbrella"}
    hm3d = {"chair", "bed", "plant", "toilet", "tv", "sofa"}
    assert paper | hm3d <= real


def _convert_in_process(args: tuple[Path, Path]) -> tuple[str, ...]:
    furniture_dir, cache_dir = args
    (spec,) = read_furniture_dir(furniture_dir)
    asset = AssetCache(AssetCacheConfig(cache_dir=cache_dir, furniture_dir=furniture_dir)).get(spec)
    return tuple(p.mesh_path.read_text() for p in asset.parts)


@pytest.mark.slow
def test_processes_converting_the_same_asset_at_once_all_get_complete_files(furniture_dir: Path,
                                                                            tmp_path: Path) -> None:
    cache_dir = tmp_path / "cache"
    with multiprocessing.get_context("spawn").Pool(4) as pool:
        meshes = pool.map(_convert_in_process, [(furniture_dir, cache_dir)] * 8)
    assert all(m == meshes[0] and all(m) for m in meshes)
    (spec,) = read_furniture_dir(furniture_dir)
    folder = AssetCache(AssetCacheConfig(cache_dir=cache_dir, furniture_dir=furniture_dir)).asset_dir(spec)
    assert [p.name for p in folder.parent.iterdir()] == [folder.name]  # no private folder left behind
    assert list(read_attribution(cache_dir)) == [spec.asset_id]


def test_a_folder_left_half_written_is_converted_again(furniture_dir: Path, tmp_path: Path) -> None:
    (spec,) = read_furniture_dir(furniture_dir)
    cache = AssetCache(AssetCacheConfig(cache_dir=tmp_path / "cache", furniture_dir=furniture_dir))
    folder = cache.asset_dir(spec)
    folder.mkdir(parents=True)
    (folder / "part_0.obj").write_text("v 0 0")  # a conversion killed before its manifest
    asset = cache.get(spec)
    assert read_manifest(folder / "asset.json") == asset and len(asset.parts) == 2
