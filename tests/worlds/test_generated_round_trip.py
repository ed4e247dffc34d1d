"""Every generated house can be saved and loaded: the world file of a generated house of either layout loads
back (the validator accepts whatever the generator makes) as the same world, with the same digest.

Seeds are drawn by Hypothesis with a fixed seed, so that CI sees the same houses on every run. Furnishing
makes a house far dearer to generate than to save and load (0.2-0.4 s a house), so a few houses run
unmarked, the fifty a layout the other world tests share are marked slow, and the sweep of a few thousand is marked
sweep (``make sweep``). Floor plans alone (rooms, walls and doors, where the wall and door rules apply) are
cheap: a few hundred run unmarked, two thousand marked slow.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from finder.errors import ConfigError
from worlds.floorplan import generate_floor_plan
from worlds.generator import GENERATOR_VERSION, GeneratorConfig, Layout, generate_world
from worlds.io import world_digest, world_from_json, world_to_dict
from worlds.model import World, WorldMetadata

SEEDS = st.integers(min_value=0, max_value=2**32 - 1)
FAST_HOUSES = 4  # per layout, unmarked
SWEEP_HOUSES = 1500  # per layout, marked sweep (make sweep: minutes)
FAST_PLANS = 300
SLOW_PLANS = 2000


def fixed(examples: int) -> settings:
    """``examples`` cases from a fixed seed, no example database and no deadline."""
    return settings(max_examples=examples, derandomize=True, database=None, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow], print_blob=False)


def house(seed: int, layout: Layout) -> World | None:
    """The generated house of ``seed``, or None where the generator says it has none (a ConfigError)."""
    try:
        return generate_world(seed, GeneratorConfig(layout=layout))
    except ConfigError:
        return None


def assert_round_trip(world: World | None) -> None:
    if world is None:
        return
    loaded = world_from_json(json.dumps(world_to_dict(world), indent=1))
    assert loaded == world
    assert world_digest(loaded) == world_digest(world)


def floor_plan_world(seed: int) -> World:
    plan = generate_floor_plan(np.random.default_rng(seed))
    return World(plan.rooms, plan.walls, plan.doors, (), WorldMetadata(seed, GENERATOR_VERSION, "semantic"))


@pytest.mark.parametrize(
    ("seed", "layout"),
    [
        (10059, "semantic"),  # a wall 1 mm long (4.376 to 4.377), 1e-16 m short of the bound as a float
        (10059, "shuffled"),
        (1720, "semantic"),  # a door wall exactly 1.4 m long: the door's free play came out negative
        (7658, "shuffled"),  # the same
    ],
)
def test_houses_that_once_failed_to_generate_or_load(seed: int, layout: Layout) -> None:
    assert_round_trip(generate_world(seed, GeneratorConfig(layout=layout)))


@pytest.mark.parametrize("layout", ["semantic", "shuffled"])
def test_the_generator_makes_a_house_of_most_seeds(layout: Layout) -> None:
    """The sweeps skip the seeds the generator declines: they test something only if it declines few."""
    assert sum(house(seed, layout) is not None for seed in range(5)) >= 4


@pytest.mark.parametrize("layout", ["semantic", "shuffled"])
@fixed(FAST_HOUSES)
@given(seed=SEEDS)
def test_drawn_houses_load_as_generated(layout: Layout, seed: int) -> None:
    assert_round_trip(house(seed, layout))


@fixed(FAST_PLANS)
@given(SEEDS)
def test_drawn_floor_plans_load_as_generated(seed: int) -> None:
    assert_round_trip(floor_plan_world(seed))


@pytest.mark.slow  # builds the fifty shuffled houses where make quick has not
def test_the_shared_houses_load_as_generated(
    semantic_worlds: dict[int, World], shuffled_worlds: dict[int, World]
) -> None:
    """The houses of seeds 0-49 of both layouts, which the other world tests generate anyway."""
    for world in (*semantic_worlds.values(), *shuffled_worlds.values()):
        assert_round_trip(world)


@pytest.mark.sweep
@pytest.mark.parametrize("layout", ["semantic", "shuffled"])
@fixed(SWEEP_HOUSES)
@given(seed=SEEDS)
def test_thousands_of_houses_load_as_generated(layout: Layout, seed: int) -> None:
    assert_round_trip(house(seed, layout))


@pytest.mark.slow
@fixed(SLOW_PLANS)
@given(SEEDS)
def test_thousands_of_floor_plans_load_as_generated(seed: int) -> None:
    assert_round_trip(floor_plan_world(seed))
