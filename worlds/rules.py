"""Furnishing rules as plain data: room type -> groups of objects and how they are placed.

These tables are the ground truth of the generated worlds. The method never reads them: it
only sees pixels and what its perception reports.

A ``Group`` has an anchor (one of ``anchor`` categories, drawn at random) placed by
``placement``:

* ``wall``: back against a wall, front facing into the room;
* ``corner``: back against a wall, one side against the adjacent wall;
* ``middle``: free in the room, aligned with the room's axes;
* ``on``: on top of an already placed receptacle of the room (categories ``receptacles``),
  at its drop-on-top height; on the floor against a wall if the room has none.

Each ``Item`` is placed relative to the anchor or to an earlier item (``of``: 0 = the anchor,
k = the k-th item): ``front`` (in front, ``gap_m`` away; ``faces`` the reference or keeps its
orientation), ``beside`` (left/right, backs aligned), ``around`` (chairs round a table),
``end`` (at the left/right end, facing it) or ``on_top``.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Item:
    category: str
    relation: str
    count: tuple[int, int] = (1, 1)
    gap_m: tuple[float, float] = (0.02, 0.1)
    of: int = 0
    faces: bool = False
    probability: float = 1.0
    required: bool = False


@dataclass(frozen=True)
class Group:
    anchor: tuple[str, ...]
    placement: str
    items: tuple[Item, ...] = ()
    count: tuple[int, int] = (1, 1)
    probability: float = 1.0
    receptacles: tuple[str, ...] = ()


PLACEMENTS = ("wall", "corner", "middle", "on")
RELATIONS = ("front", "beside", "around", "end", "on_top")

SMALL_RECEPTACLES = ("coffee table", "dining table", "table", "desk", "counter", "nightstand",
                     "chest of drawers", "cabinet", "tv stand")


def _on(*categories: str, where: tuple[str, ...] = SMALL_RECEPTACLES, p: float = 0.5,
        count: tuple[int, int] = (1, 1)) -> Group:
    return Group(categories, "on", count=count, probability=p, receptacles=where)


def _floor(*categories: str, placement: str = "wall", p: float = 1.0, count: tuple[int, int] = (1, 1)) -> Group:
    return Group(categories, placement, count=count, probability=p)


TV_GROUP = Group(("tv stand",), "wall", (
    Item("tv", "on_top", required=True),
    Item("sofa", "front", gap_m=(1.2, 2.2), faces=True, required=True),
    Item("coffee table", "front", gap_m=(0.35, 0.5), of=2, probability=0.9),
    Item("remote", "on_top", of=3, probability=0.7),
    Item("plant", "beside", gap_m=(0.05, 0.3), probability=0.5),
))
DESK_GROUP = Group(("desk",), "wall", (
    Item("chair", "front", gap_m=(0.05, 0.15), faces=True, required=True),
    Item("laptop", "on_top", probability=0.8),
    Item("lamp", "on_top", probability=0.6),
    Item("keyboard", "on_top", probability=0.5),
))
BED_GROUP = Group(("bed",), "wall", (
    Item("nightstand", "beside", count=(1, 2), gap_m=(0.03, 0.1), probability=0.9),
    Item("lamp", "on_top", of=1, probability=0.7),
    Item("teddy bear", "on_top", probability=0.2),
))
DINING_GROUP = Group(("dining table",), "middle", (
    Item("chair", "around", count=(4, 6), gap_m=(0.03, 0.1), required=True),
    Item("bowl", "on_top", probability=0.5),
    Item("vase", "on_top", probability=0.4),
))
KITCHEN_TABLE = Group(("table",), "middle", (Item("chair", "around", count=(2, 4), gap_m=(0.03, 0.1)),),
                      probability=0.45)
LOUNGE_GROUP = Group(("sofa",), "wall", (
    Item("coffee table", "front", gap_m=(0.35, 0.5), required=True),
    Item("armchair", "end", count=(1, 2), gap_m=(0.3, 0.5), of=1, faces=True, required=True),
    Item("lamp", "beside", gap_m=(0.05, 0.2), probability=0.6),
))

ROOM_RULES: dict[str, tuple[Group, ...]] = {
    "living room": (
        TV_GROUP,
        _floor("fireplace", p=0.3),
        _floor("armchair", placement="corner", p=0.6),
        _floor("bookshelf", p=0.5),
        _floor("lamp", placement="corner", p=0.7),
        _floor("plant", placement="corner", p=0.8, count=(1, 2)),
        _floor("cabinet", p=0.3),
        _floor("garbage bin", p=0.3),
        _on("book", "vase", "cup", "clock", "laptop", p=0.7, count=(1, 3)),
        _on("teddy bear", where=("sofa", "armchair"), p=0.15),
        _floor("backpack", p=0.2),
    ),
    "lounge": (
        LOUNGE_GROUP,
        _floor("fireplace", p=0.6),
        _floor("bookshelf", p=0.5),
        _floor("plant", placement="corner", p=0.8),
        _floor("lamp", placement="corner", p=0.5),
        _floor("garbage bin", p=0.4),
        _on("laptop", "book", "cup", "remote", p=0.6, count=(1, 2)),
    ),
    "kitchen": (
        Group(("counter",), "wall", count=(1, 3)),
        _floor("refrigerator", placement="corner"),
        _floor("oven"),
        _on("microwave", where=("counter",), p=0.8),
        _on("toaster", where=("counter",), p=0.6),
        _on("bowl", "cup", "bottle", where=("counter", "table"), p=0.8, count=(1, 3)),
        KITCHEN_TABLE,
        _floor("garbage bin", p=0.8),
        _floor("stool", p=0.35),
        _floor("washing machine", p=0.25),
        _floor("sink", p=0.2),
    ),
    "dining room": (
        DINING_GROUP,
        _floor("cabinet", p=0.6),
        _floor("plant", placement="corner", p=0.7),
        _floor("lamp", placement="corner", p=0.3),
        _on("clock", "bottle", "cup", where=("cabinet", "dining table"), p=0.6),
    ),
    "bedroom": (
        BED_GROUP,
        _floor("wardrobe", p=0.8),
        _floor("chest of drawers", p=0.5),
        Group(("desk",), "wall", (Item("chair", "front", gap_m=(0.05, 0.15), faces=True),), probability=0.2),
        _floor("plant", placement="corner", p=0.3),
        _floor("backpack", "suitcase", "shoes", p=0.6),
        _on("book", "clock", "handbag", "cup", "laptop", where=("nightstand", "chest of drawers", "desk"), p=0.6),
        _on("tv", where=("chest of drawers",), p=0.15),
    ),
    "bathroom": (
        _floor("toilet"),
        _floor("sink"),
        _floor("bathtub", "shower", placement="corner", p=0.9),
        _floor("towel", p=0.6),
        _floor("garbage bin", placement="corner", p=0.5),
        _floor("washing machine", p=0.2),
    ),
    "study": (
        DESK_GROUP,
        _floor("bookshelf", count=(1, 2)),
        _floor("garbage bin", placement="corner", p=0.6),
        _floor("backpack", p=0.5),
        _floor("plant", placement="corner", p=0.4),
        _floor("cabinet", p=0.3),
        _floor("armchair", placement="corner", p=0.25),
        _on("book", "cup", "keyboard", where=("desk", "cabinet"), p=0.7),
    ),
    "hallway": (
        _floor("shoes"),
        _floor("umbrella"),
        _floor("coat rack", placement="corner"),
        _floor("cabinet", p=0.3),
        _floor("plant", placement="corner", p=0.3),
        _floor("backpack", "handbag", "suitcase", p=0.3),
    ),
}

# The categories every room of a type must hold (the tests check them over many seeds).
PRIORITY: dict[str, tuple[str, ...]] = {
    "living room": ("sofa", "tv"),
    "lounge": ("sofa", "armchair", "coffee table"),
    "kitchen": ("counter", "refrigerator", "oven"),
    "dining room": ("dining table", "chair"),
    "bedroom": ("bed",),
    "bathroom": ("toilet", "sink"),
    "study": ("desk", "chair", "bookshelf"),
    "hallway": ("shoes", "umbrella", "coat rack"),
}


def rule_categories() -> set[str]:
    """Every category some rule can place."""
    out: set[str] = set()
    for groups in ROOM_RULES.values():
        for g in groups:
            out.update(g.anchor)
            out.update(i.category for i in g.items)
    return out
