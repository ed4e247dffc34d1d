"""The set of assets a generator may place, by category (metadata only, no meshes)."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np

from finder.errors import ConfigError
from worlds.assets.primitives import primitive_specs
from worlds.assets.spec import AssetSpec

AssetSource = Literal["auto", "primitive", "sh3d"]
DEFAULT_FURNITURE_DIR = Path("/usr/share/sweethome3d/furniture")


@dataclass(frozen=True)
class AssetCatalog:
    """Assets by category. Every vocabulary category has at least its primitive."""

    specs: tuple[AssetSpec, ...]

    def for_category(self, category: str, prefer_real: bool = True) -> tuple[AssetSpec, ...]:
        found = tuple(s for s in self.specs if s.category == category)
        real = tuple(s for s in found if s.source != "primitive")
        return real if (prefer_real and real) else tuple(s for s in found if s.source == "primitive") or found

    def choose(self, category: str, rng: np.random.Generator) -> AssetSpec:
        options = self.for_category(category)
        if not options:
            raise ConfigError(f"no asset for category {category!r}")
        return options[int(rng.integers(len(options)))]

    def by_id(self, asset_id: str) -> AssetSpec | None:
        for s in self.specs:
            if s.asset_id == asset_id:
                return s
        return None

    @property
    def has_real_assets(self) -> bool:
        return any(s.source != "primitive" for s in self.specs)


def primitive_catalog() -> AssetCatalog:
    return AssetCatalog(primitive_specs())


def load_catalog(source: AssetSource = "auto", furniture_dir: Path = DEFAULT_FURNITURE_DIR) -> AssetCatalog:
    """``primitive``: fallback only; ``sh3d``: require the Debian package; ``auto``: sh3d if present."""
    if source not in ("auto", "primitive", "sh3d"):
        raise ConfigError(f"asset source must be 'auto', 'primitive' or 'sh3d', got {source!r}")
    if source == "primitive":
        return primitive_catalog()
    from worlds.assets.sh3d import read_furniture_dir  # local: only needed with the package

    catalogues = sorted(furniture_dir.glob("*.sh3f")) if furniture_dir.is_dir() else []
    if not catalogues:
        if source == "sh3d":
            raise ConfigError(
                f"asset source 'sh3d' needs the sweethome3d-furniture package: no *.sh3f in {furniture_dir}"
            )
        return primitive_catalog()
    return AssetCatalog(_merge(read_furniture_dir(furniture_dir), primitive_specs()))


def _merge(real: Iterable[AssetSpec], primitives: Iterable[AssetSpec]) -> tuple[AssetSpec, ...]:
    return (*real, *primitives)
