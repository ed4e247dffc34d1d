"""The object vocabulary: canonical category names, synonyms and COCO labels.

Both the worlds (which objects exist) and the method's perception (which detector labels mean
which category) map names through this table. It holds names only: no placement rules, no
sizes, nothing about where an object tends to be.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from finder.errors import FinderError


class UnknownCategoryError(FinderError, KeyError):
    """A label that no vocabulary category or synonym matches."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else "unknown category"


@dataclass(frozen=True)
class Category:
    """One object category.

    ``coco_id`` is the id in the 91-id COCO label map (the one SSD-MobileNet COCO graphs emit)
    and ``coco_name`` its label there, both ``None`` when COCO has no such class. ``sources``
    says which benchmark vocabularies list it: ``hm3d``, ``mp3d``, ``paper`` (the real-world
    targets of the Finder paper) or ``coco``.
    """

    name: str
    synonyms: tuple[str, ...] = ()
    coco_id: int | None = None
    coco_name: str | None = None
    sources: tuple[str, ...] = ()


def _c(
    name: str, synonyms: tuple[str, ...] = (), coco: tuple[int, str] | None = None, sources: str = ""
) -> Category:
    coco_id, coco_name = coco if coco is not None else (None, None)
    return Category(name, synonyms, coco_id, coco_name, tuple(sources.split()))


VOCABULARY: tuple[Category, ...] = (
    # HM3D ObjectNav categories.
    _c("chair", ("dining chair", "office chair", "armless chair"), (62, "chair"), "hm3d mp3d coco"),
    _c("bed", ("double bed", "single bed"), (65, "bed"), "hm3d mp3d coco"),
    _c("plant", ("potted plant", "houseplant", "flower pot", "indoor plant"), (64, "potted plant"),
       "hm3d mp3d coco"),
    _c("toilet", ("toilets", "wc", "lavatory"), (70, "toilet"), "hm3d mp3d coco"),
    _c("tv", ("television", "tv monitor", "tv_monitor", "monitor", "flat screen"), (72, "tv"),
       "hm3d mp3d coco"),
    _c("sofa", ("couch", "settee"), (63, "couch"), "hm3d mp3d coco"),
    # Matterport3D categories that fit a house.
    _c("table", ("side table", "console table"), None, "mp3d"),
    _c("dining table", ("kitchen table",), (67, "dining table"), "mp3d coco"),
    _c("coffee table", ("low table", "cocktail table"), None, "mp3d"),
    _c("cabinet", ("cupboard", "sideboard"), None, "mp3d"),
    _c("chest of drawers", ("dresser", "chest_of_drawers", "drawers cabinet", "drawers"), None, "mp3d"),
    _c("stool", ("bar stool", "footstool"), None, "mp3d"),
    _c("towel", ("towel rack", "bath towel"), None, "mp3d"),
    _c("shower", ("shower stall", "shower cabin"), None, "mp3d"),
    _c("bathtub", ("bath", "tub"), None, "mp3d"),
    _c("counter", ("kitchen counter", "worktop", "lower cabinet"), None, "mp3d"),
    _c("fireplace", ("hearth", "chimney"), None, "mp3d paper"),
    _c("armchair", ("easy chair", "lounge chair"), None, "mp3d"),
    # The Finder paper's real-world targets (fireplace is above).
    _c("garbage bin", ("trash can", "dustbin", "trashcan", "waste bin", "bin", "recycling bin"), None,
       "paper"),
    _c("laptop", ("notebook computer", "notebook"), (73, "laptop"), "paper coco"),
    _c("shoes", ("shoe", "sneakers", "sneaker", "slippers", "boots"), None, "paper"),
    _c("backpack", ("rucksack", "knapsack", "school bag"), (27, "backpack"), "paper coco"),
    _c("lamp", ("desk lamp", "floor lamp", "table lamp", "standing lamp"), None, "paper"),
    _c("umbrella", ("parasol",), (28, "umbrella"), "paper coco"),
    # Common COCO household classes.
    _c("refrigerator", ("fridge", "freezer"), (82, "refrigerator"), "coco"),
    _c("oven", ("stove", "cooker", "range"), (79, "oven"), "coco"),
    _c("microwave", ("microwave oven",), (78, "microwave"), "coco"),
    _c("toaster", (), (80, "toaster"), "coco"),
    _c("sink", ("washbasin", "basin", "wash basin"), (81, "sink"), "mp3d coco"),
    _c("book", ("books",), (84, "book"), "coco"),
    _c("clock", ("wall clock", "alarm clock"), (85, "clock"), "coco"),
    _c("vase", (), (86, "vase"), "coco"),
    _c("cup", ("mug", "coffee cup", "coffee mug"), (47, "cup"), "coco"),
    _c("bottle", ("water bottle",), (44, "bottle"), "coco"),
    _c("bowl", (), (51, "bowl"), "coco"),
    _c("remote", ("remote control", "tv remote control"), (75, "remote"), "coco"),
    _c("keyboard", ("computer keyboard",), (76, "keyboard"), "coco"),
    _c("handbag", ("purse",), (31, "handbag"), "coco"),
    _c("suitcase", ("luggage", "trolley case"), (33, "suitcase"), "coco"),
    _c("teddy bear", ("teddy", "stuffed animal"), (88, "teddy bear"), "coco"),
    # Other furniture a house has.
    _c("desk", ("writing desk", "office desk", "computer desk"), None, ""),
    _c("nightstand", ("bedside table", "night table"), None, ""),
    _c("bookshelf", ("bookcase", "shelves", "shelf"), None, "mp3d"),
    _c("wardrobe", ("closet", "armoire"), None, ""),
    _c("tv stand", ("television cabinet", "tv cabinet", "media console"), None, ""),
    _c("coat rack", ("coat stand", "hall stand", "clothes rack"), None, ""),
    _c("washing machine", ("washer", "clothes washing machine"), None, ""),
)


def _normalise(label: str) -> str:
    return re.sub(r"[\s_\-]+", " ", label.strip().lower())


def _build_index() -> dict[str, str]:
    index: dict[str, str] = {}
    for category in VOCABULARY:
        for alias in (category.name, *category.synonyms, *((category.coco_name,) if category.coco_name else ())):
            index.setdefault(_normalise(alias), category.name)
    return index


_INDEX: dict[str, str] = _build_index()  # read-only after import
_BY_NAME: dict[str, Category] = {c.name: c for c in VOCABULARY}
CATEGORY_NAMES: tuple[str, ...] = tuple(c.name for c in VOCABULARY)


def canonical_name(label: str) -> str | None:
    """The canonical category of a name, synonym or COCO label, or ``None`` if it matches nothing."""
    return _INDEX.get(_normalise(label))


def require_category(label: str) -> str:
    """Like :func:`canonical_name` but raises :class:`UnknownCategoryError` naming the label."""
    name = canonical_name(label)
    if name is None:
        raise UnknownCategoryError(f"unknown object category {label!r} (not in finder.vocabulary)")
    return name


def category(name: str) -> Category:
    """The :class:`Category` of a canonical name or any of its synonyms."""
    return _BY_NAME[require_category(name)]


def from_coco_id(coco_id: int) -> str | None:
    """The canonical category of a COCO (91-id map) class id, ``None`` for non-household classes."""
    for c in VOCABULARY:
        if c.coco_id == coco_id:
            return c.name
    return None


def categories_from(source: str) -> tuple[str, ...]:
    """The categories a benchmark vocabulary lists (``hm3d``, ``mp3d``, ``paper`` or ``coco``), in order."""
    names = tuple(c.name for c in VOCABULARY if source in c.sources)
    if not names:
        raise UnknownCategoryError(f"no category lists the source {source!r}")
    return names


HM3D_TARGETS: tuple[str, ...] = categories_from("hm3d")  # the ObjectNav six
PAPER_TARGETS: tuple[str, ...] = categories_from("paper")  # the paper's seven real-world targets
