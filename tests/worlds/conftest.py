"""Shared worlds for the tests: generated once per session (primitive assets, no pybullet)."""

from __future__ import annotations

import pytest

from worlds.generator import GeneratorConfig, generate_world
from worlds.model import World

N_SEEDS = 50


@pytest.fixture(scope="session")
def semantic_worlds() -> dict[int, World]:
    return {seed: generate_world(seed) for seed in range(N_SEEDS)}


@pytest.fixture(scope="session")
def shuffled_worlds() -> dict[int, World]:
    return {seed: generate_world(seed, GeneratorConfig(layout="shuffled")) for seed in range(N_SEEDS)}
