"""The converted-asset cache (outside the repository) and its ATTRIBUTION file.

Layout: ``<cache_dir>/v<converter>/<catalogue>/<model id>/{part_*.obj, asset.json}`` (a textured
part also has its ``part_*.mtl`` and ``part_*.png``) and
``<cache_dir>/ATTRIBUTION.json`` + ``ATTRIBUTION.txt`` crediting every converted model.
"""

from __future__ import annotations

import fcntl
import json
import os
import re
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from worlds.assets.catalog import DEFAULT_FURNITURE_DIR
from worlds.assets.convert import ConvertConfig, convert_asset
from worlds.assets.manifest import CONVERTER_VERSION, ConvertedAsset, read_manifest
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
        """The converted asset, converting (and crediting) it if it is not cached yet.

        Safe for several processes at once (the workers of a benchmark): each converts into a
        private folder and publishes it with one rename, so no process ever loads a file another
        is still writing; the first to publish wins and the others use its files.
        """
        folder = self.asset_dir(spec)
        cached = read_manifest(folder / "asset.json")
        if cached is not None:
            return cached
        catalogue = self.config.furniture_dir / f"{spec.catalogue}.sh3f"
        folder.parent.mkdir(parents=True, exist_ok=True)
        private = Path(tempfile.mkdtemp(prefix=f".{folder.name}.", dir=folder.parent))
        try:
            convert_asset(spec, catalogue, private, self.config.convert)
            _publish(private, folder)
        finally:
            shutil.rmtree(private, ignore_errors=True)
        published = read_manifest(folder / "asset.json")
        if published is None:
            raise OSError(f"the converted asset {spec.asset_id} did not appear in {folder}")
        record_attribution(self.config.cache_dir, spec)
        return published


def _publish(private: Path, folder: Path) -> None:
    """Rename ``private`` to ``folder`` unless a complete conversion is already there; a folder left
    incomplete (by a process killed mid-write before conversions were published) is replaced."""
    for _ in range(2):
        try:
            os.rename(private, folder)
            return
        except OSError:  # the folder exists: another process published first, or a leftover
            if read_manifest(folder / "asset.json") is not None:
                return
            shutil.rmtree(folder, ignore_errors=True)
    raise OSError(f"cannot publish the converted asset to {folder}")


@contextmanager
def _locked(cache_dir: Path) -> Iterator[None]:
    with (cache_dir / ".lock").open("a") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def _write_atomic(path: Path, text: str) -> None:
    partial = path.with_name(f".{path.name}.{os.getpid()}")
    partial.write_text(text, encoding="utf-8")
    os.replace(partial, path)


def record_attribution(cache_dir: Path, spec: AssetSpec) -> None:
    """Add ``spec`` to the attribution files next to the cache."""
    cache_dir.mkdir(parents=True, exist_ok=True)
    with _locked(cache_dir):  # read-modify-write: one process at a time, or credits are lost
        entries = read_attribution(cache_dir)
        entries[spec.asset_id] = {"name": spec.name, "category": spec.category, "creator": spec.creator,
                                  "license": spec.license, "catalogue": spec.catalogue}
        _write_atomic(cache_dir / ATTRIBUTION_JSON, json.dumps(entries, indent=1, sort_keys=True))
        _write_atomic(cache_dir / ATTRIBUTION_TXT, format_credits(entries))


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
