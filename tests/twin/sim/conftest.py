"""Fixtures for PyBullet DIRECT-mode tests of the twin."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from twin.sim.sim_config import SimConfig
from twin.sim.simulation import Simulation


@pytest.fixture
def sim() -> Iterator[Simulation]:
    simulation = Simulation(SimConfig(renderer="tiny"))
    yield simulation
    simulation.close()
