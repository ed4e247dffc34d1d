"""Shared set-up for the twin's PyBullet DIRECT-mode tests."""

from __future__ import annotations

import numpy as np

from finder.types import Pose2D
from twin.sim.robot import TurtleBot2
from twin.sim.robot_config import TurtleBot2Config
from twin.sim.scenery import add_empty_room
from twin.sim.simulation import Simulation

ORIGIN = Pose2D(0.0, 0.0, 0.0)


def make_robot(
    sim: Simulation, start: Pose2D = ORIGIN, seed: int = 0, config: TurtleBot2Config | None = None, room_m: float = 12.0
) -> TurtleBot2:
    """A TurtleBot2 in an empty square room of side ``room_m`` centred on the origin."""
    floor, _ = add_empty_room(sim, room_m, room_m)
    return TurtleBot2(sim, np.random.default_rng(seed), start, config, ground_body_ids=frozenset({floor}))
