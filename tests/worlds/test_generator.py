"""Properties of generated houses over 50 seeds (primitive assets, pure python)."""

from __future__ import annotations

from collections import Counter

import pytest

from finder.vocabulary import CATEGORY_NAMES
from worlds.floorplan import ROOM_AREA_M2
from worlds.generator import GeneratorConfig, generate_world
from worlds.io import world_to_dict
from worlds.model import World
from worlds.occupancy import reachable_rooms
from worlds.rules import PRIORITY
from worlds.validation import validate_world


def test_house_sizes_rooms_walls_and_doors(semantic_worlds: dict[int, World]) -> None:
    n_rooms: Counter[int] = Counter()
    for world in semantic_worlds.values():
        assert 3 <= len(world.rooms) <= 10
        assert 40.0 - 1e-6 <= world.area_m2 <= 250.0 + 1e-6
        assert all(w.height_m == 2.5 for w in world.walls)
        assert all(w.thickness_m == (0.2 if w.exterior else 0.1) for w in world.walls)
        assert all(0.8 - 1e-9 <= d.width_m <= 1.2 + 1e-9 for d in world.doors)
        assert len(world.doors) >= len(world.rooms) - 1
        n_rooms[len(world.rooms)] += 1
    assert min(n_rooms) == 3 and max(n_rooms) >= 9


def test_l_shaped_rooms_occur(semantic_worlds: dict[int, World]) -> None:
    shapes = Counter(len(r.polygon) for w in semantic_worlds.values() for r in w.rooms)
    assert shapes[4] > 0 and shapes[6] > 0


def test_bathrooms_are_smaller_than_living_rooms(semantic_worlds: dict[int, World]) -> None:
    for world in semantic_worlds.values():
        bath = [r.area_m2 for r in world.rooms if r.room_type == "bathroom"]
        living = [r.area_m2 for r in world.rooms if r.room_type == "living room"]
        assert max(bath) < min(living)
    assert ROOM_AREA_M2["bathroom"][1] < ROOM_AREA_M2["living room"][0]


def test_every_room_reachable_by_the_robot(semantic_worlds: dict[int, World]) -> None:
    for seed, world in semantic_worlds.items():
        reach = reachable_rooms(world, radius_m=0.18, resolution_m=0.05)
        assert all(reach.values()), f"seed {seed}: unreachable {[r for r, ok in reach.items() if not ok]}"


def test_no_interpenetration_and_valid(semantic_worlds: dict[int, World]) -> None:
    for world in semantic_worlds.values():
        validate_world(world)  # raises on overlapping objects or objects outside every room


def test_every_room_has_its_priority_objects(semantic_worlds: dict[int, World]) -> None:
    for seed, world in semantic_worlds.items():
        for room in world.rooms:
            present = {o.category for o in world.objects_in(room.room_id)}
            missing = set(PRIORITY[room.room_type]) - present
            assert not missing, f"seed {seed} {room.room_id} lacks {missing}"


def test_every_vocabulary_category_appears_across_seeds(semantic_worlds: dict[int, World]) -> None:
    seen = {o.category for w in semantic_worlds.values() for o in w.objects}
    assert set(CATEGORY_NAMES) - seen == set()


def test_small_objects_stand_on_their_receptacle(semantic_worlds: dict[int, World]) -> None:
    n_on_top = 0
    for world in semantic_worlds.values():
        by_id = {o.instance_id: o for o in world.objects}
        for o in world.objects:
            if o.support_id is not None:
                n_on_top += 1
                assert o.pose.z_m > 0.0 and o.pose.z_m <= by_id[o.support_id].top_z_m + 1e-9
            else:
                assert o.pose.z_m == 0.0
    assert n_on_top > 50


@pytest.mark.slow
def test_shuffled_holds_the_same_objects(
    semantic_worlds: dict[int, World], shuffled_worlds: dict[int, World]
) -> None:
    moved = 0
    for seed, sem in semantic_worlds.items():
        shu = shuffled_worlds[seed]
        assert shu.rooms == sem.rooms and shu.doors == sem.doors
        key = lambda w: Counter((o.instance_id, o.category, o.asset_id, o.size_m) for o in w.objects)  # noqa: E731
        assert key(shu) == key(sem)
        assert shu.metadata.layout == "shuffled"
        assert all(o.support_id is None and o.pose.z_m == 0.0 for o in shu.objects)
        moved += sum(a.pose != b.pose for a, b in zip(sem.objects, shu.objects, strict=True))
        validate_world(shu)
    assert moved > 0


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 7])
def test_shuffled_worlds_stay_reachable(shuffled_worlds: dict[int, World], seed: int) -> None:
    assert all(reachable_rooms(shuffled_worlds[seed], 0.18).values())


def test_same_seed_same_world_different_seed_different_world(semantic_worlds: dict[int, World]) -> None:
    assert world_to_dict(generate_world(3)) == world_to_dict(semantic_worlds[3])
    assert world_to_dict(semantic_worlds[3]) != world_to_dict(semantic_worlds[4])


def test_fixed_room_list() -> None:
    world = generate_world(1, GeneratorConfig(room_types=("kitchen", "bathroom", "study")))
    assert sorted(r.room_type for r in world.rooms) == ["bathroom", "kitchen", "study"]
