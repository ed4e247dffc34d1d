"""Seeded floor plans: a rectangular or L-shaped house split recursively into typed rooms.

The outline is cut like a squarified treemap: each region's room list is divided into two
groups of balanced area and the region is cut across its longer side in that ratio. A room
marked L-shaped takes a full-height strip plus the top of the neighbouring strip. Doors
follow a random spanning tree of the room adjacency graph (public rooms preferred as hubs)
plus a few extra doors between public rooms, so every room is reachable.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from finder.errors import ConfigError
from worlds.model import ROOM_TYPES, Door, Point, Room, Wall
from worlds.walls import WallConfig, build_walls, door_in_wall, shared_walls

# Area ranges per room type in m^2 (after ProcTHOR-style room specs; bathrooms are smallest).
ROOM_AREA_M2: dict[str, tuple[float, float]] = {
    "living room": (18.0, 34.0),
    "kitchen": (8.0, 16.0),
    "dining room": (10.0, 18.0),
    "bedroom": (10.0, 18.0),
    "bathroom": (4.0, 8.0),
    "study": (7.0, 12.0),
    "hallway": (5.0, 10.0),
    "lounge": (12.0, 24.0),
}
PUBLIC_ROOMS = frozenset({"living room", "hallway", "lounge", "dining room", "kitchen"})
L_CAPABLE = frozenset({"living room", "lounge", "kitchen"})
_EXTRA_POOL: tuple[tuple[str, int], ...] = (
    ("bedroom", 3), ("hallway", 1), ("dining room", 1), ("study", 1), ("lounge", 1), ("bathroom", 2),
)


@dataclass(frozen=True)
class FloorPlanConfig:
    min_rooms: int = 3
    max_rooms: int = 10
    min_area_m2: float = 40.0
    max_area_m2: float = 250.0
    min_room_side_m: float = 1.9
    max_aspect: float = 3.2
    door_width_m: tuple[float, float] = (0.8, 1.2)
    door_end_margin_m: float = 0.3
    size_factor: tuple[float, float] = (0.9, 1.5)  # one draw per house scales every room's area
    l_house_probability: float = 0.35
    l_room_probability: float = 0.35
    extra_door_probability: float = 0.3
    walls: WallConfig = field(default_factory=WallConfig)
    max_attempts: int = 200

    def __post_init__(self) -> None:
        if not 1 <= self.min_rooms <= self.max_rooms:
            raise ConfigError(f"min_rooms/max_rooms must satisfy 1 <= min <= max, got {self.min_rooms}, "
                              f"{self.max_rooms}")
        lo, hi = self.door_width_m
        if not 0.5 <= lo <= hi:
            raise ConfigError(f"door_width_m must be an increasing pair >= 0.5 m, got {self.door_width_m}")


@dataclass(frozen=True)
class FloorPlan:
    rooms: tuple[Room, ...]
    walls: tuple[Wall, ...]
    doors: tuple[Door, ...]


@dataclass
class _Spec:
    room_type: str
    area_m2: float
    l_shaped: bool = False


Rect = tuple[float, float, float, float]  # x0, y0, x1, y1


def sample_room_types(n_rooms: int, rng: np.random.Generator) -> list[str]:
    """Living room, kitchen, bathroom first; then bedrooms and others (a hallway from 5 rooms)."""
    types = ["living room", "kitchen", "bathroom"][:n_rooms]
    if n_rooms >= 5:
        types.append("hallway")
    if n_rooms >= 4:
        types.append("bedroom")
    limits = {"bedroom": 3, "hallway": 1, "dining room": 1, "study": 1, "lounge": 1, "bathroom": 2}
    while len(types) < n_rooms:
        pool = [(t, w) for t, w in _EXTRA_POOL if types.count(t) < limits[t]]
        weights = np.array([w for _, w in pool], dtype=float)
        types.append(pool[int(rng.choice(len(pool), p=weights / weights.sum()))][0])
    return types


def generate_floor_plan(
    rng: np.random.Generator, config: FloorPlanConfig | None = None, room_types: list[str] | None = None
) -> FloorPlan:
    """A connected floor plan; ``room_types`` fixes the rooms, else 3-10 are drawn."""
    cfg = config or FloorPlanConfig()
    if room_types is not None:
        bad = [t for t in room_types if t not in ROOM_TYPES]
        if bad or not room_types:
            raise ConfigError(f"rooms: unknown room type(s) {bad} (known: {', '.join(ROOM_TYPES)})")
        if len(room_types) > 12:
            raise ConfigError(f"rooms: at most 12 rooms, got {len(room_types)}")
    for _ in range(cfg.max_attempts):
        types = list(room_types) if room_types else sample_room_types(
            int(rng.integers(cfg.min_rooms, cfg.max_rooms + 1)), rng)
        plan = _try_plan(types, rng, cfg)
        if plan is not None:
            return plan
    raise ConfigError(f"rooms: could not lay out {room_types} in {cfg.max_attempts} attempts")


def _try_plan(types: list[str], rng: np.random.Generator, cfg: FloorPlanConfig) -> FloorPlan | None:
    factor = float(rng.uniform(*cfg.size_factor))
    specs = [_Spec(t, factor * float(rng.uniform(*ROOM_AREA_M2[t]))) for t in types]
    total = sum(s.area_m2 for s in specs)
    scale = min(max(total, cfg.min_area_m2 + 0.5), cfg.max_area_m2 - 0.5) / total  # margin for rounding
    for s in specs:
        s.area_m2 *= scale
        s.l_shaped = s.room_type in L_CAPABLE and len(specs) >= 3 and rng.random() < cfg.l_room_probability
    rng.shuffle(specs)
    specs.sort(key=lambda s: not s.l_shaped)  # an L room must lead its region
    rooms = _layout(specs, rng, cfg)
    if rooms is None:
        return None
    walls = build_walls(rooms, cfg.walls)
    doors = _place_doors(rooms, walls, rng, cfg)
    if doors is None:
        return None
    return FloorPlan(rooms, walls, doors)


def _layout(specs: list[_Spec], rng: np.random.Generator, cfg: FloorPlanConfig) -> tuple[Room, ...] | None:
    total = sum(s.area_m2 for s in specs)
    aspect = float(rng.uniform(1.0, 1.7))
    polys: list[tuple[_Spec, tuple[Point, ...]]] = []
    if len(specs) >= 4 and rng.random() < cfg.l_house_probability:
        # An L-shaped house: a main block and a wing, each tiled on its own.
        k = int(rng.integers(1, max(2, len(specs) // 2) + 1))
        wing, main = specs[:k], specs[k:]
        a_main, a_wing = sum(s.area_m2 for s in main), sum(s.area_m2 for s in wing)
        h = math.sqrt(a_main / aspect)
        w_main = a_main / h
        w_wing = min(w_main * float(rng.uniform(0.4, 0.8)), a_wing / cfg.min_room_side_m)
        h_wing = a_wing / w_wing
        if not (_split(main, (0.0, 0.0, w_main, h), rng, cfg, polys)
                and _split(wing, (0.0, h, w_wing, h + h_wing), rng, cfg, polys)):
            return None
    else:
        h = math.sqrt(total / aspect)
        if not _split(specs, (0.0, 0.0, total / h, h), rng, cfg, polys):
            return None
    return _name_rooms(polys)


def _name_rooms(polys: list[tuple[_Spec, tuple[Point, ...]]]) -> tuple[Room, ...]:
    counts: dict[str, int] = {}
    rooms = []
    for spec, poly in polys:
        counts[spec.room_type] = counts.get(spec.room_type, 0) + 1
        rid = f"{spec.room_type.replace(' ', '_')}_{counts[spec.room_type]}"
        rooms.append(Room(rid, spec.room_type, tuple((round(x, 3), round(y, 3)) for x, y in poly)))
    return tuple(rooms)


def _ok_rect(r: Rect, cfg: FloorPlanConfig, room_type: str) -> bool:
    w, h = r[2] - r[0], r[3] - r[1]
    short, long_ = min(w, h), max(w, h)
    max_aspect = cfg.max_aspect * (1.6 if room_type == "hallway" else 1.0)
    return short >= cfg.min_room_side_m and long_ / short <= max_aspect


def _rect_poly(r: Rect) -> tuple[Point, ...]:
    x0, y0, x1, y1 = r
    return ((x0, y0), (x1, y0), (x1, y1), (x0, y1))


def _split(
    specs: list[_Spec], r: Rect, rng: np.random.Generator, cfg: FloorPlanConfig,
    out: list[tuple[_Spec, tuple[Point, ...]]],
) -> bool:
    if len(specs) == 1:
        if not _ok_rect(r, cfg, specs[0].room_type):
            return False
        out.append((specs[0], _rect_poly(r)))
        return True
    first = specs[0]
    if first.l_shaped and _split_l(specs, r, rng, cfg, out):
        return True
    order = sorted(range(len(specs)), key=lambda i: -specs[i].area_m2)
    group_a: list[_Spec] = []
    group_b: list[_Spec] = []
    for i in order:  # greedy balanced partition, randomised tie-break
        sa, sb = sum(s.area_m2 for s in group_a), sum(s.area_m2 for s in group_b)
        (group_a if sa < sb or (sa == sb and rng.random() < 0.5) else group_b).append(specs[i])
    frac = sum(s.area_m2 for s in group_a) / sum(s.area_m2 for s in specs)
    x0, y0, x1, y1 = r
    if x1 - x0 >= y1 - y0:
        xm = x0 + frac * (x1 - x0)
        ra, rb = (x0, y0, xm, y1), (xm, y0, x1, y1)
    else:
        ym = y0 + frac * (y1 - y0)
        ra, rb = (x0, y0, x1, ym), (x0, ym, x1, y1)
    return _split(group_a, ra, rng, cfg, out) and _split(group_b, rb, rng, cfg, out)


def _split_l(
    specs: list[_Spec], r: Rect, rng: np.random.Generator, cfg: FloorPlanConfig,
    out: list[tuple[_Spec, tuple[Point, ...]]],
) -> bool:
    """Give ``specs[0]`` an L: a full strip of ``r`` plus the end of the remaining strip."""
    first, rest = specs[0], specs[1:]
    x0, y0, x1, y1 = r
    transpose = (x1 - x0) < (y1 - y0)
    W, H = (y1 - y0, x1 - x0) if transpose else (x1 - x0, y1 - y0)
    a1 = first.area_m2 * float(rng.uniform(0.55, 0.75))
    a2 = first.area_m2 - a1
    wa = a1 / H
    hb = a2 / max(W - wa, 1e-6)
    if wa < cfg.min_room_side_m or hb < cfg.min_room_side_m or H - hb < cfg.min_room_side_m:
        return False
    if W - wa < cfg.min_room_side_m:
        return False
    # Local frame: u along W, v along H; L = strip [0, wa] x [0, H] + [wa, W] x [H - hb, H].
    flip_u, flip_v = rng.random() < 0.5, rng.random() < 0.5
    local_l = [(0, 0), (wa, 0), (wa, H - hb), (W, H - hb), (W, H), (0, H)]
    rest_rect_local = (wa, 0.0, W, H - hb)

    def to_world(u: float, v: float) -> Point:
        u = W - u if flip_u else u
        v = H - v if flip_v else v
        return (x0 + v, y0 + u) if transpose else (x0 + u, y0 + v)

    poly = [to_world(u, v) for u, v in local_l]
    if _signed(poly) < 0:
        poly.reverse()
    corners = [to_world(rest_rect_local[0], rest_rect_local[1]), to_world(rest_rect_local[2], rest_rect_local[3])]
    rest_rect = (min(c[0] for c in corners), min(c[1] for c in corners),
                 max(c[0] for c in corners), max(c[1] for c in corners))
    mark = len(out)
    out.append((first, tuple(poly)))
    if _split(rest, rest_rect, rng, cfg, out):
        return True
    del out[mark:]
    return False


def _signed(poly: list[Point]) -> float:
    return sum(a[0] * b[1] - b[0] * a[1] for a, b in zip(poly, poly[1:] + poly[:1], strict=True))


def _place_doors(
    rooms: tuple[Room, ...], walls: tuple[Wall, ...], rng: np.random.Generator, cfg: FloorPlanConfig
) -> tuple[Door, ...] | None:
    kind = {r.room_id: r.room_type for r in rooms}
    lo_w, hi_w = cfg.door_width_m
    candidates: list[tuple[float, frozenset[str], Wall]] = []
    for pair, ws in shared_walls(walls).items():
        wall = max(ws, key=lambda w: w.length_m)
        if wall.length_m < lo_w + 2 * cfg.door_end_margin_m:
            continue
        n_public = sum(kind[r] in PUBLIC_ROOMS for r in pair)
        weight = {2: 0.0, 1: 1.0, 0: 3.0}[n_public] + float(rng.random())
        candidates.append((weight, pair, wall))
    candidates.sort(key=lambda c: c[0])
    parent = {r.room_id: r.room_id for r in rooms}

    def find(a: str) -> str:
        while parent[a] != a:
            a = parent[a]
        return a

    chosen: list[tuple[frozenset[str], Wall]] = []
    for _, pair, wall in candidates:  # Kruskal on random weights
        a, b = sorted(pair)
        ra, rb = find(a), find(b)
        if ra != rb:
            parent[ra] = rb
            chosen.append((pair, wall))
        elif all(kind[r] in PUBLIC_ROOMS for r in pair) and rng.random() < cfg.extra_door_probability:
            chosen.append((pair, wall))
    if len({find(r.room_id) for r in rooms}) != 1:
        return None
    doors = []
    for i, (pair, wall) in enumerate(chosen):
        width = min(round(float(rng.uniform(lo_w, hi_w)) / 0.05) * 0.05, wall.length_m - 2 * cfg.door_end_margin_m)
        width = max(width, lo_w)
        # The walls offered are at least a door and its two margins long, but a wall of exactly that length
        # (1.4 m) leaves a free play of -6e-17 m in floats: the door then sits at the middle.
        half_free = max((wall.length_m - width) / 2 - cfg.door_end_margin_m, 0.0)
        along = wall.length_m / 2 + float(rng.uniform(-half_free, half_free))
        a, b = sorted(pair)
        doors.append(door_in_wall(wall, f"door_{i}", along, round(width, 3), (a, b)))
    return tuple(doors)
