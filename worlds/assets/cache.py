"""The converted-asset cache (outside the repository) and its ATTRIBUTION file.

Layout: ``<cache_dir>/v<converter>/<catalogue>/<model id>/{part_*.obj, asset.json}`` (a textured
part also has its ``part_*.mtl`` and ``part_*.png``) and
``<cache_dir>/ATTRIBUTION.json`` + ``ATTRIBUTION.txt`` crediting every converted model.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from pathlib import Path

from worlds.assets.catalog import DEFAULT_FURNITURE_DIR
from worlds.assets.convert import CONVERTER_VERSION, ConvertConfig, ConvertedAsset, convert_asset, read_manifest
from worlds.assets.spec import AssetSpec

DEFAULT_CACHE_DIR = Path.home() / ".cache" / "finder-twin" / "assets"
ATTRIBUTION_JSON = "ATTRIBUTION.json"
ATTRIBUTION_TXT = "ATTRIBUTION.txt"


@dataclass(frozen=True)
class AssetCacheConfig:
    cache_dir: Path = DEFAULT_CACHE_DIR
    furniture_dir: Path = DEFAULT_FURNITURE_DIR
    convert: ConvertConfig = field(default_factory=ConvertConfig)


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "_", name)


class AssetCache:
    """Converts sh3d assets on first use and reuses them afterwards."""

    def __init__(self, config: AssetCacheConfig | None = None) -> None:
        self.config = config or AssetCacheConfig()

    def asset_dir(self, spec: AssetSpec) -> Path:
        model_id = spec.asset_id.rsplit(":", 1)[-1]
        return self.config.cache_dir / f"v{CONVERTER_VERSION}" / _safe(spec.catalogue) / _safe(model_id)

    def get(self, spec: AssetSpec) -> ConvertedAsset:
        """The converted asset, converting (and crediting) it if it is not cached yet."""
        folder = self.asset_dir(spec)
        cached = read_manifest(folder / "asset.json")
        if cached is not None:
            return cached
        catalogue = self.config.furniture_dir / f"{spec.catalogue}.sh3f"
        converted = convert_asset(spec, catalogue, folder, self.config.convert)
        record_attribution(self.config.cache_dir, spec)
        return converted


def record_attribution(cache_dir: Path, spec: AssetSpec) -> None:
    """Add ``spec`` to the attribution files next to the cache."""
    cache_dir.mkdir(parents=True, exist_ok=True)
    entries = read_attribution(cache_dir)
    entries[spec.asset_id] = {"name": spec.name, "category": spec.category, "creator": spec.creator,
                              "license": spec.license, "catalogue": spec.catalogue}
    (cache_dir / ATTRIBUTION_JSON).write_text(json.dumps(entries, indent=1, sort_keys=True), encoding="utf-8")
    (cache_dir / ATTRIBUTION_TXT).write_text(format_credits(entries), encoding="utf-8")


def read_attribution(cache_dir: Path) -> dict[str, dict[str, str]]:
    try:
        data = json.loads((cache_dir / ATTRIBUTION_JSON).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def format_credits(entries: dict[str, dict[str, str]]) -> str:
    if not entries:
        return "No Sweet Home 3D models have been converted yet (the primitive library needs no credits).\n"
    lines = ["3D models from the Sweet Home 3D furniture catalogues (package sweethome3d-furniture),",
             "converted for rendering by finder-twin. Model: author - license [catalogue]", ""]
    for asset_id in sorted(entries):
        e = entries[asset_id]
        lines.append(f"{e.get('name', asset_id)} ({e.get('category', '')}): {e.get('creator', 'unknown')} - "
                     f"{e.get('license', 'unknown')} [{e.get('catalogue', '')}]")
    return "\n".join(lines) + "\n"
