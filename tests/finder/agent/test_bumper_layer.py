"""The bumper layer: contacts become obstacles in the grid the navigator plans on."""

from __future__ import annotations

import math

import numpy as np
import pytest

from finder.agent.navigation import BumperLayer, BumperLayerConfig
from finder.mapping.grid import OCCUPIED, GridSpec, OccupancyGrid
from finder.types import Pose2D

SPEC = GridSpec.centered(4.0, 4.0, 0.05)


def _free() -> OccupancyGrid:
    return OccupancyGrid(SPEC, np.zeros(SPEC.shape, dtype=np.int8))


def test_a_press_is_marked_at_the_pressed_bumper_segment() -> None:
    layer = BumperLayer(BumperLayerConfig(contact_ahead_m=0.2))
    assert layer.record(Pose2D(0.0, 0.0, math.pi / 2)) == pytest.approx((0.0, 0.2))  # the centre bumper
    left = layer.record(Pose2D(1.0, 0.0, 0.0), math.radians(60.0))  # the left one: 60 degrees to the left
    assert left == pytest.approx((1.0 + 0.2 * 0.5, 0.2 * math.sqrt(3.0) / 2))


def test_overlay_marks_a_disc_and_leaves_the_input_alone() -> None:
    layer = BumperLayer(BumperLayerConfig(contact_ahead_m=0.2, mark_radius_m=0.08))
    grid = _free()
    assert layer.overlay(grid) is grid  # no contact yet
    layer.record(Pose2D(0.0, 0.0, 0.0))
    out = layer.overlay(grid)
    r, c = (int(v) for v in SPEC.world_to_cell(0.2, 0.0))
    assert out.data[r, c] == OCCUPIED and int((out.data == OCCUPIED).sum()) < 20
    far_r, far_c = (int(v) for v in SPEC.world_to_cell(-0.5, 0.0))
    assert out.data[far_r, far_c] == 0 and int(grid.data.max()) == 0


def test_old_marks_are_forgotten_beyond_the_cap() -> None:
    layer = BumperLayer(BumperLayerConfig(max_marks=2))
    for x in (0.0, 0.5, 1.0):
        layer.record(Pose2D(x, 0.0, 0.0))
    assert len(layer.marks) == 2 and layer.marks[0][0] > 0.5


def test_marks_expire_after_the_memory() -> None:
    layer = BumperLayer(BumperLayerConfig(memory_s=10.0))
    layer.record(Pose2D(0.0, 0.0, 0.0), now_s=5.0)
    grid = _free()
    assert int(layer.overlay(grid, now_s=15.0).data.max()) == OCCUPIED
    assert layer.overlay(grid, now_s=15.1) is grid and layer.marks == ()
