"""The seeded house generator: floor plan, then furniture by the rules (or shuffled)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from finder.errors import ConfigError
from worlds.assets.catalog import AssetCatalog, primitive_catalog
from worlds.floorplan import FloorPlanConfig, generate_floor_plan, sample_room_types
from worlds.furnish import FurnishConfig, RoomFurnisher
from worlds.model import World, WorldMetadata
from worlds.shuffle import shuffle_layout

GENERATOR_VERSION = "finder-worlds-1"
Layout = Literal["semantic", "shuffled"]


@dataclass(frozen=True)
class GeneratorConfig:
    floor_plan: FloorPlanConfig = field(default_factory=FloorPlanConfig)
    furnish: FurnishConfig = field(default_factory=FurnishConfig)
    layout: Layout = "semantic"
    room_types: tuple[str, ...] | None = None
    max_attempts: int = 20

    def __post_init__(self) -> None:
        if self.layout not in ("semantic", "shuffled"):
            raise ConfigError(f"layout must be 'semantic' or 'shuffled', got {self.layout!r}")


def generate_world(seed: int, config: GeneratorConfig | None = None, catalog: AssetCatalog | None = None) -> World:
    """The world of ``seed``: the same seed, config and catalogue always give the same world.

    The ``shuffled`` layout holds exactly the objects of the ``semantic`` world of the same
    seed, placed uniformly at random over free floor.
    """
    cfg = config or GeneratorConfig()
    cat = catalog or primitive_catalog()
    layout_seq, shuffle_seq = np.random.SeedSequence(seed).spawn(2)
    rng = np.random.default_rng(layout_seq)
    fp = cfg.floor_plan
    # The room list is drawn once, so that big houses are not replaced by small ones on retries.
    room_types = list(cfg.room_types) if cfg.room_types else sample_room_types(
        int(rng.integers(fp.min_rooms, fp.max_rooms + 1)), rng)
    for _ in range(cfg.max_attempts):
        plan = generate_floor_plan(rng, fp, room_types)
        skeleton = World(plan.rooms, plan.walls, plan.doors, (),
                         WorldMetadata(seed, GENERATOR_VERSION, "semantic"))
        furnisher = RoomFurnisher(skeleton, cat, rng, cfg.furnish)
        if not furnisher.furnish():
            continue
        world = World(plan.rooms, plan.walls, plan.doors, tuple(furnisher.objects), skeleton.metadata)
        if cfg.layout == "shuffled":
            shuffled = shuffle_layout(world, np.random.default_rng(shuffle_seq), cfg.furnish)
            if shuffled is None:
                raise ConfigError(f"seed {seed}: the shuffled layout found no free floor for every object")
            return shuffled
        return world
    raise ConfigError(f"seed {seed}: no furnished world in {cfg.max_attempts} attempts (rooms {cfg.room_types})")
