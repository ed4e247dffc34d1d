"""Asset metadata the generator needs (sizes, drop-on-top heights), independent of meshes."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class AssetSpec:
    """One placeable model. ``size_m`` = (width, depth, height); ``drop_on_top_m`` is the height
    at which small objects stand on it (``None``: nothing goes on top). ``source`` is
    ``"primitive"`` or ``"sh3d"``; ``asset_id`` is unique across sources.
    """

    asset_id: str
    category: str
    size_m: tuple[float, float, float]
    source: str
    name: str = ""
    drop_on_top_m: float | None = None
    creator: str = ""
    license: str = ""
    catalogue: str = ""
    model_path: str = ""  # inside the catalogue zip (sh3d only)

    @property
    def footprint_m2(self) -> float:
        return self.size_m[0] * self.size_m[1]


PRIMITIVE_PREFIX = "prim:"


def primitive_asset_id(category: str) -> str:
    return PRIMITIVE_PREFIX + category.replace(" ", "_")
