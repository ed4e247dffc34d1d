"""The primitive fallback library: every vocabulary category as boxes, cylinders and spheres.

Sizes are typical real-world dimensions (width, depth, height in metres). Parts are given in
fractions of the bounding box (centre and extent along width/depth/height) so one template
serves every size. The front of each model faces -y (see ``worlds.model``).
"""

from __future__ import annotations

from dataclasses import dataclass

from finder.vocabulary import CATEGORY_NAMES
from worlds.assets.spec import AssetSpec, primitive_asset_id

Rgba = tuple[float, float, float, float]


@dataclass(frozen=True)
class PrimitivePart:
    """``shape`` is ``box``, ``cylinder`` (diameter = min of the x/y extents) or ``sphere``."""

    shape: str
    center_frac: tuple[float, float, float]
    extent_frac: tuple[float, float, float]
    rgba: Rgba


def _rgb(r: int, g: int, b: int, a: float = 1.0) -> Rgba:
    return (r / 255, g / 255, b / 255, a)


WOOD, DARK_WOOD, WHITE, GREY, BLACK = _rgb(166, 118, 72), _rgb(96, 64, 40), _rgb(235, 235, 230), \
    _rgb(140, 140, 145), _rgb(30, 30, 32)
FABRIC_BLUE, FABRIC_GREEN, FABRIC_RED = _rgb(70, 90, 150), _rgb(80, 130, 80), _rgb(160, 60, 55)
LEAF, TERRACOTTA, STEEL, BEIGE = _rgb(50, 120, 45), _rgb(180, 90, 50), _rgb(190, 195, 200), _rgb(220, 205, 170)

P = PrimitivePart


def _table(top: Rgba, leg: Rgba, t: float = 0.06) -> tuple[PrimitivePart, ...]:
    legs = tuple(P("box", (x, y, (1 - t) / 2), (0.06, 0.06, 1 - t), leg) for x in (0.05, 0.95) for y in (0.05, 0.95))
    return (P("box", (0.5, 0.5, 1 - t / 2), (1, 1, t), top), *legs)


def _chair(seat: Rgba, frame: Rgba) -> tuple[PrimitivePart, ...]:
    legs = tuple(P("box", (x, y, 0.25), (0.08, 0.08, 0.5), frame) for x in (0.06, 0.94) for y in (0.06, 0.94))
    return (P("box", (0.5, 0.5, 0.52), (1, 1, 0.06), seat), P("box", (0.5, 0.94, 0.77), (1, 0.1, 0.46), seat), *legs)


def _sofa(fabric: Rgba) -> tuple[PrimitivePart, ...]:
    return (P("box", (0.5, 0.45, 0.25), (1, 0.9, 0.5), fabric), P("box", (0.5, 0.9, 0.6), (1, 0.2, 0.8), fabric),
            P("box", (0.05, 0.45, 0.4), (0.1, 0.9, 0.3), fabric), P("box", (0.95, 0.45, 0.4), (0.1, 0.9, 0.3), fabric))


def _cabinet(body: Rgba, front: Rgba) -> tuple[PrimitivePart, ...]:
    return (P("box", (0.5, 0.52, 0.5), (1, 0.96, 1), body), P("box", (0.5, 0.02, 0.5), (0.92, 0.04, 0.9), front))


def _box(c: Rgba) -> tuple[PrimitivePart, ...]:
    return (P("box", (0.5, 0.5, 0.5), (1, 1, 1), c),)


def _cyl(c: Rgba) -> tuple[PrimitivePart, ...]:
    return (P("cylinder", (0.5, 0.5, 0.5), (1, 1, 1), c),)


def _shelf(c: Rgba) -> tuple[PrimitivePart, ...]:
    sides = (P("box", (0.03, 0.5, 0.5), (0.06, 1, 1), c), P("box", (0.97, 0.5, 0.5), (0.06, 1, 1), c),
             P("box", (0.5, 0.97, 0.5), (1, 0.06, 1), c))
    boards = tuple(P("box", (0.5, 0.5, z), (1, 1, 0.04), c) for z in (0.02, 0.35, 0.68, 0.98))
    books = (P("box", (0.3, 0.5, 0.47), (0.4, 0.7, 0.2), FABRIC_RED), P("box", (0.7, 0.5, 0.8), (0.4, 0.7, 0.2),
                                                                        FABRIC_BLUE))
    return sides + boards + books


_PARTS: dict[str, tuple[tuple[float, float, float], tuple[PrimitivePart, ...], float | None]] = {
    "chair": ((0.45, 0.5, 0.9), _chair(FABRIC_BLUE, DARK_WOOD), None),
    "bed": ((1.6, 2.05, 0.9), (P("box", (0.5, 0.5, 0.15), (1, 1, 0.3), DARK_WOOD),
                               P("box", (0.5, 0.48, 0.4), (0.96, 0.94, 0.2), WHITE),
                               P("box", (0.5, 0.98, 0.5), (1, 0.04, 1), DARK_WOOD),
                               P("box", (0.5, 0.35, 0.52), (0.98, 0.6, 0.06), FABRIC_BLUE)), 0.5),
    "plant": ((0.45, 0.45, 1.0), (P("cylinder", (0.5, 0.5, 0.15), (0.6, 0.6, 0.3), TERRACOTTA),
                                  P("sphere", (0.5, 0.5, 0.62), (1, 1, 0.76), LEAF)), None),
    "toilet": ((0.4, 0.65, 0.78), (P("cylinder", (0.5, 0.35, 0.25), (0.9, 0.65, 0.5), WHITE),
                                   P("box", (0.5, 0.88, 0.6), (1, 0.24, 0.8), WHITE)), None),
    "tv": ((1.1, 0.25, 0.7), (P("box", (0.5, 0.5, 0.03), (0.4, 0.8, 0.06), BLACK),
                              P("box", (0.5, 0.5, 0.2), (0.06, 0.2, 0.3), BLACK),
                              P("box", (0.5, 0.5, 0.65), (1, 0.16, 0.7), BLACK)), None),
    "sofa": ((2.0, 0.9, 0.85), _sofa(FABRIC_GREEN), 0.45),
    "armchair": ((0.85, 0.85, 0.85), _sofa(FABRIC_RED), 0.45),
    "table": ((0.8, 0.6, 0.75), _table(WOOD, WOOD), 0.75),
    "dining table": ((1.6, 0.9, 0.75), _table(WOOD, DARK_WOOD), 0.75),
    "coffee table": ((1.1, 0.6, 0.42), _table(DARK_WOOD, DARK_WOOD, 0.12), 0.42),
    "desk": ((1.3, 0.7, 0.75), _table(WHITE, GREY), 0.75),
    "nightstand": ((0.45, 0.4, 0.55), _cabinet(WOOD, DARK_WOOD), 0.55),
    "cabinet": ((1.0, 0.45, 0.9), _cabinet(WHITE, GREY), 0.9),
    "chest of drawers": ((0.9, 0.5, 0.85), _cabinet(WOOD, DARK_WOOD), 0.85),
    "counter": ((1.2, 0.6, 0.9), (*_cabinet(WHITE, GREY), P("box", (0.5, 0.5, 0.98), (1, 1, 0.04), GREY)), 0.9),
    "bookshelf": ((0.9, 0.35, 1.8), _shelf(WOOD), None),
    "wardrobe": ((1.2, 0.6, 2.0), _cabinet(BEIGE, WOOD), None),
    "tv stand": ((1.4, 0.45, 0.5), _cabinet(DARK_WOOD, BLACK), 0.5),
    "stool": ((0.38, 0.38, 0.65), (P("cylinder", (0.5, 0.5, 0.95), (1, 1, 0.1), FABRIC_RED),
                                   P("cylinder", (0.5, 0.5, 0.45), (0.2, 0.2, 0.9), STEEL)), None),
    "towel": ((0.6, 0.1, 1.1), (P("box", (0.5, 0.5, 0.5), (0.08, 0.5, 1), STEEL),
                                P("box", (0.5, 0.5, 0.7), (1, 0.3, 0.5), FABRIC_BLUE)), None),
    "shower": ((0.9, 0.9, 2.0), (P("box", (0.5, 0.5, 0.02), (1, 1, 0.04), WHITE),
                                 P("box", (0.5, 0.98, 0.5), (1, 0.04, 1), _rgb(200, 220, 235)),
                                 P("box", (0.02, 0.5, 0.5), (0.04, 1, 1), _rgb(200, 220, 235))), None),
    "bathtub": ((1.7, 0.75, 0.55), (P("box", (0.5, 0.5, 0.5), (1, 1, 1), WHITE),
                                    P("box", (0.5, 0.5, 0.97), (0.85, 0.75, 0.06), _rgb(170, 200, 220))), None),
    "fireplace": ((1.4, 0.5, 1.2), (P("box", (0.5, 0.5, 0.45), (1, 1, 0.9), _rgb(150, 80, 60)),
                                    P("box", (0.5, 0.02, 0.35), (0.5, 0.04, 0.45), BLACK),
                                    P("box", (0.5, 0.5, 0.95), (1.0, 1.0, 0.1), GREY)), None),
    "garbage bin": ((0.35, 0.35, 0.6), _cyl(_rgb(60, 110, 70)), None),
    "laptop": ((0.34, 0.24, 0.22), (P("box", (0.5, 0.5, 0.05), (1, 1, 0.1), GREY),
                                    P("box", (0.5, 0.95, 0.55), (1, 0.08, 0.9), BLACK)), None),
    "shoes": ((0.3, 0.3, 0.12), (P("box", (0.25, 0.5, 0.5), (0.4, 1, 1), _rgb(200, 40, 40)),
                                 P("box", (0.75, 0.5, 0.5), (0.4, 1, 1), _rgb(200, 40, 40))), None),
    "backpack": ((0.32, 0.2, 0.45), (P("box", (0.5, 0.55, 0.5), (1, 0.9, 1), _rgb(40, 60, 120)),
                                     P("box", (0.5, 0.08, 0.35), (0.7, 0.16, 0.5), _rgb(30, 45, 95))), None),
    "lamp": ((0.35, 0.35, 1.5), (P("cylinder", (0.5, 0.5, 0.01), (0.8, 0.8, 0.02), BLACK),
                                 P("cylinder", (0.5, 0.5, 0.4), (0.08, 0.08, 0.8), STEEL),
                                 P("cylinder", (0.5, 0.5, 0.88), (1, 1, 0.24), BEIGE)), None),
    "umbrella": ((0.25, 0.25, 0.9), (P("cylinder", (0.5, 0.5, 0.55), (1, 1, 0.7), _rgb(20, 30, 90)),
                                     P("cylinder", (0.5, 0.5, 0.1), (0.3, 0.3, 0.2), BLACK)), None),
    "refrigerator": ((0.7, 0.7, 1.8), _cabinet(STEEL, GREY), None),
    "oven": ((0.6, 0.6, 0.9), (*_cabinet(WHITE, BLACK), P("box", (0.5, 0.5, 0.99), (1, 1, 0.02), BLACK)), 0.9),
    "microwave": ((0.5, 0.38, 0.3), _cabinet(GREY, BLACK), None),
    "toaster": ((0.28, 0.18, 0.2), _box(STEEL), None),
    "sink": ((0.6, 0.48, 0.85), (P("box", (0.5, 0.6, 0.4), (0.3, 0.3, 0.8), WHITE),
                                 P("box", (0.5, 0.5, 0.9), (1, 1, 0.2), WHITE)), None),
    "book": ((0.16, 0.24, 0.04), _box(FABRIC_RED), None),
    "clock": ((0.3, 0.1, 0.3), (P("cylinder", (0.5, 0.5, 0.5), (1, 1, 1), WHITE),), None),
    "vase": ((0.15, 0.15, 0.3), _cyl(_rgb(60, 140, 170)), None),
    "cup": ((0.09, 0.09, 0.1), _cyl(WHITE), None),
    "bottle": ((0.08, 0.08, 0.3), _cyl(_rgb(40, 130, 60, 1.0)), None),
    "bowl": ((0.18, 0.18, 0.08), _cyl(BEIGE), None),
    "remote": ((0.05, 0.18, 0.025), _box(BLACK), None),
    "keyboard": ((0.44, 0.14, 0.03), _box(_rgb(50, 50, 55)), None),
    "handbag": ((0.32, 0.14, 0.26), _box(_rgb(120, 60, 30)), None),
    "suitcase": ((0.45, 0.26, 0.68), _box(_rgb(60, 60, 70)), None),
    "teddy bear": ((0.28, 0.22, 0.35), (P("sphere", (0.5, 0.5, 0.3), (1, 1, 0.6), _rgb(150, 100, 60)),
                                        P("sphere", (0.5, 0.5, 0.8), (0.6, 0.7, 0.4), _rgb(150, 100, 60))), None),
    "coat rack": ((0.5, 0.5, 1.8), (P("cylinder", (0.5, 0.5, 0.01), (1, 1, 0.02), DARK_WOOD),
                                    P("cylinder", (0.5, 0.5, 0.5), (0.1, 0.1, 1), DARK_WOOD),
                                    P("box", (0.5, 0.5, 0.9), (0.9, 0.1, 0.03), DARK_WOOD)), None),
    "washing machine": ((0.6, 0.6, 0.85), (*_box(WHITE), P("box", (0.5, 0.01, 0.55), (0.5, 0.02, 0.5),
                                                          _rgb(90, 100, 110))), 0.85),
}


def primitive_parts(category: str) -> tuple[PrimitivePart, ...]:
    return _PARTS[category][1]


def primitive_specs() -> tuple[AssetSpec, ...]:
    """One primitive asset per vocabulary category (raises if a category has none: a bug)."""
    missing = [c for c in CATEGORY_NAMES if c not in _PARTS]
    if missing:
        raise RuntimeError(f"primitive library lacks categories {missing}")
    return tuple(
        AssetSpec(primitive_asset_id(c), c, _PARTS[c][0], "primitive", name=f"primitive {c}",
                  drop_on_top_m=_PARTS[c][2], creator="finder-twin", license="MIT", catalogue="primitives")
        for c in CATEGORY_NAMES
    )
