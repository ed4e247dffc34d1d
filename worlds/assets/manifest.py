"""A converted asset: its parts, and the ``asset.json`` manifest beside them that the asset cache reads.

``CONVERTER_VERSION`` (of :mod:`worlds.assets.convert`'s output) is stamped in every manifest and
names the cache's folder; a manifest of another version, or one whose files are missing, reads as
None, so the cache converts the model again.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

CONVERTER_VERSION = "4"
Rgba = tuple[float, float, float, float]


@dataclass(frozen=True)
class ConvertedPart:
    """One mesh of an asset; ``texture_path`` (the image its MTL names) is None for a plain colour."""

    mesh_path: Path
    rgba: Rgba
    texture_path: Path | None = None


@dataclass(frozen=True)
class ConvertedAsset:
    asset_id: str
    size_m: tuple[float, float, float]
    parts: tuple[ConvertedPart, ...]


def _part_entry(part: ConvertedPart) -> dict[str, object]:
    entry: dict[str, object] = {"file": part.mesh_path.name, "rgba": list(part.rgba)}
    if part.texture_path is not None:
        entry["texture"] = part.texture_path.name
    return entry


def write_manifest(asset: ConvertedAsset, path: Path) -> None:
    doc = {"converter_version": CONVERTER_VERSION, "asset_id": asset.asset_id, "size_m": list(asset.size_m),
           "parts": [_part_entry(p) for p in asset.parts]}
    path.write_text(json.dumps(doc, indent=1), encoding="utf-8")


def _read_part(folder: Path, entry: dict[str, object]) -> ConvertedPart:
    rgba = entry["rgba"]
    texture = entry.get("texture")
    if not isinstance(rgba, list) or not isinstance(entry["file"], str) or not isinstance(texture, str | None):
        raise TypeError("a part entry of the wrong shape")
    return ConvertedPart(folder / entry["file"], (rgba[0], rgba[1], rgba[2], rgba[3]),
                         None if texture is None else folder / texture)


def _part_files(part: ConvertedPart) -> list[Path]:
    if part.texture_path is None:
        return [part.mesh_path]
    return [part.mesh_path, part.mesh_path.with_suffix(".mtl"), part.texture_path]


def read_manifest(path: Path) -> ConvertedAsset | None:
    """The converted asset described by ``path``, or None if missing, stale or broken."""
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
        if doc.get("converter_version") != CONVERTER_VERSION:
            return None
        parts = tuple(_read_part(path.parent, p) for p in doc["parts"])
        size = doc["size_m"]
    except (OSError, ValueError, KeyError, TypeError, IndexError):
        return None
    if not all(f.is_file() for p in parts for f in _part_files(p)):
        return None
    return ConvertedAsset(doc["asset_id"], (size[0], size[1], size[2]), parts)
