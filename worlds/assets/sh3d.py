"""Read Sweet Home 3D furniture catalogues (``*.sh3f`` zips) and map them to the vocabulary.

A catalogue's ``PluginFurnitureCatalog.properties`` (Java properties, ISO-8859-1 with
``\\uXXXX`` escapes) lists entries ``key#N``: id, name, category, tags, width/depth/height in
cm, dropOnTopElevation in cm, model (path inside the zip), creator, license. Only entries
whose name maps to a vocabulary category and whose size is plausible for it are kept.
"""

from __future__ import annotations

import re
import zipfile
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

from finder.vocabulary import canonical_name
from worlds.assets.primitives import primitive_specs
from worlds.assets.spec import AssetSpec

PROPERTIES_NAME = "PluginFurnitureCatalog.properties"
SH3D_PREFIX = "sh3d:"

# Catalogue names that are not a vocabulary name or synonym as written.
NAME_MAP: dict[str, str] = {
    "toilets unit": "toilet", "washbasin": "sink", "sink cabinet": "sink", "small lavatory": "sink",
    "sofa 3 seats": "sofa", "sofa 2 seats": "sofa", "winchester sofa": "sofa", "rattan sofa": "sofa",
    "clear sofa": "sofa", "burlap sofa": "sofa", "winchester armchair": "armchair",
    "modern armchair": "armchair", "rattan armchair": "armchair", "chair with cushion": "chair",
    "oak chair": "chair", "teck chair": "chair", "cafe chair": "chair", "osaka chair": "chair",
    "residential trashcan": "garbage bin", "bullet trash can": "garbage bin", "woman shoes": "shoes",
    "mocassin": "shoes", "tv 16:9": "tv", "large fridge": "refrigerator", "small oven": "oven",
    "full bookcase": "bookshelf", "vertical shelves": "bookshelf", "glass table": "table",
    "wooden table": "dining table", "oak table": "dining table", "round table": "dining table",
    "table with tablecloth": "dining table", "wooden desk": "desk", "desk table": "desk",
    "dresser with drawers": "chest of drawers", "drawers cabinet": "chest of drawers",
    "lower cabinet": "counter", "small lower cabinet": "counter", "television cabinet": "tv stand",
    "tv stand": "tv stand", "shower stall": "shower", "corner bathtub": "bathtub", "island bath": "bathtub",
    "clothes washing machine": "washing machine", "indoor plant": "plant", "decorative plant": "plant",
    "little plant": "plant", "spathiphyllum": "plant", "ficus": "plant", "yucca": "plant",
    "little lamp": "lamp", "pedestal vase lamp": "lamp", "coffee mug": "cup", "plastic cup": "cup",
    "tv remote control": "remote", "apple ibook": "laptop", "hanging clothes": "coat rack",
    "wall hanger": "coat rack", "clothes rack": "coat rack", "towel rack": "towel", "bar stool": "stool",
}


def read_properties(text: str) -> dict[str, str]:
    """Parse Java ``.properties`` text (comments, continuations, ``\\uXXXX`` escapes)."""
    out: dict[str, str] = {}
    logical: list[str] = []
    for raw in text.splitlines():
        line = raw.lstrip()
        if not logical and (not line or line[0] in "#!"):
            continue
        if _continues(line):
            logical.append(line[:-1])
            continue
        logical.append(line)
        full = "".join(logical)
        logical = []
        match = re.match(r"((?:\\.|[^=:\s\\])+)\s*[=:\s]\s*(.*)$", full)
        if match:
            out[_unescape(match.group(1))] = _unescape(match.group(2))
    return out


def _continues(line: str) -> bool:
    trailing = len(line) - len(line.rstrip("\\"))
    return trailing % 2 == 1


def _unescape(value: str) -> str:
    def repl(m: re.Match[str]) -> str:
        esc = m.group(1)
        if esc.startswith("u"):
            return chr(int(esc[1:], 16))
        return {"t": "\t", "n": "\n", "r": "\r", "f": "\f"}.get(esc, esc)

    return re.sub(r"\\(u[0-9a-fA-F]{4}|.)", repl, value)


@dataclass(frozen=True)
class CatalogueEntry:
    index: int
    fields: dict[str, str]

    def get(self, key: str, default: str = "") -> str:
        return self.fields.get(key, default)

    def cm(self, key: str) -> float | None:
        try:
            return float(self.fields[key]) / 100.0
        except (KeyError, ValueError):
            return None


def read_catalogue(path: Path) -> tuple[dict[str, str], list[CatalogueEntry]]:
    """The catalogue-level fields and its numbered entries."""
    with zipfile.ZipFile(path) as archive:
        text = archive.read(PROPERTIES_NAME).decode("iso-8859-1")
    props = read_properties(text)
    header = {k: v for k, v in props.items() if "#" not in k}
    entries: dict[int, dict[str, str]] = defaultdict(dict)
    for key, value in props.items():
        name, sep, number = key.rpartition("#")
        if sep and number.isdigit():
            entries[int(number)][name] = value
    return header, [CatalogueEntry(i, entries[i]) for i in sorted(entries)]


def map_entry_category(entry: CatalogueEntry) -> str | None:
    name = entry.get("name").strip().lower()
    return NAME_MAP.get(name) or canonical_name(name)


def _plausible(size: tuple[float, float, float], typical: tuple[float, float, float]) -> bool:
    footprint, typical_fp = sorted(size[:2]), sorted(typical[:2])
    ratios = [footprint[0] / typical_fp[0], footprint[1] / typical_fp[1], size[2] / typical[2]]
    return all(0.4 <= r <= 2.5 for r in ratios)


def catalogue_license(stem: str, header: dict[str, str]) -> str:
    if header.get("license"):
        return header["license"].strip()
    return "CC-BY 3.0" if "CC-BY" in stem else ("CC0 (public domain)" if "CC-0" in stem else "see catalogue")


def entry_spec(stem: str, header: dict[str, str], entry: CatalogueEntry) -> AssetSpec | None:
    """The asset of a catalogue entry, or None if it maps to no category or is implausible."""
    category = map_entry_category(entry)
    size = (entry.cm("width"), entry.cm("depth"), entry.cm("height"))
    if (category is None or None in size or not entry.get("model") or entry.get("doorOrWindow") == "true"
            or "modelRotation" in entry.fields or "staircaseCutOutShape" in entry.fields):
        return None
    typical = {s.category: s for s in primitive_specs()}[category]
    w, d, h = (float(v) for v in size if v is not None)
    if not _plausible((w, d, h), typical.size_m):
        return None
    drop = entry.cm("dropOnTopElevation")
    drop_m = None if typical.drop_on_top_m is None else (drop if drop and 0.0 < drop <= h else h)
    return AssetSpec(
        asset_id=f"{SH3D_PREFIX}{stem}:{entry.get('id', str(entry.index))}", category=category,
        size_m=(round(w, 4), round(d, 4), round(h, 4)), source="sh3d", name=entry.get("name"),
        drop_on_top_m=None if drop_m is None else round(drop_m, 4), creator=entry.get("creator", "unknown"),
        license=entry.get("license") or catalogue_license(stem, header), catalogue=stem,
        model_path=entry.get("model"),
    )


def read_furniture_dir(furniture_dir: Path) -> list[AssetSpec]:
    """Every usable asset of every ``*.sh3f`` catalogue in ``furniture_dir`` (sorted, stable)."""
    specs: list[AssetSpec] = []
    for path in sorted(furniture_dir.glob("*.sh3f")):
        header, entries = read_catalogue(path)
        for entry in entries:
            spec = entry_spec(path.stem, header, entry)
            if spec is not None:
                specs.append(spec)
    return specs
