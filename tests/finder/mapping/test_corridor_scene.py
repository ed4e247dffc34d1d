"""A known corridor-and-room scene: a 360 deg scan from the room centre (see scenes.py).

The room spans |x|, |y| < 2 m (walls centred on x, y = +-2.025); a 1 m doorway in the east
wall opens on a corridor |y| < 0.5 m running far beyond the 4 m sensor range. Expected:
the room interior and the first ~3.8 m of corridor free, the walls occupied, everything
outside unknown, and exactly one frontier: the corridor's far end, about 3.85 m out.
"""

import math

import numpy as np
import pytest

from finder.mapping.grid import GridSpec
from finder.mapping.maps import FinderMaps
from finder.types import Pose2D

from .scenes import camera_pose, frame, room_with_corridor
from .test_maps import TableEmbedder

SPEC = GridSpec.centered(20.0, 20.0)


@pytest.fixture(scope="module")
def scanned() -> FinderMaps:
    maps = FinderMaps(SPEC, TableEmbedder(), ["tv"])
    boxes = room_with_corridor()
    for k in range(8):
        maps.update(frame(boxes, camera_pose(0.0, 0.0, k * math.pi / 4)), [], [0.5])
    return maps


def _cells(x0: float, x1: float, y0: float, y1: float) -> tuple[slice, slice]:
    r0, c0 = SPEC.world_to_cell(x0, y0)
    r1, c1 = SPEC.world_to_cell(x1, y1)
    return slice(int(r0), int(r1) + 1), slice(int(c0), int(c1) + 1)


def test_free_occupied_and_unknown_cells(scanned: FinderMaps) -> None:
    g = scanned.occupancy_grid()
    free, occ, unknown = g.free(), g.occupied(), g.unknown()
    assert np.all(free[_cells(-1.95, 1.95, -1.95, 1.95)])  # room interior
    assert np.all(free[_cells(2.1, 3.7, -0.45, 0.45)])  # corridor up to ~3.7 m
    for wall in (_cells(-2.025, -2.025, -2.0, 2.0), _cells(-2.0, 2.0, 2.025, 2.025),
                 _cells(-2.0, 2.0, -2.025, -2.025), _cells(2.025, 2.025, 0.55, 2.0),
                 _cells(2.025, 2.025, -2.0, -0.55)):
        assert np.all(occ[wall])
    assert np.all(unknown[_cells(-9.9, -2.1, -9.9, 9.9)])  # behind the west wall
    assert np.all(unknown[_cells(-2.0, 2.0, 2.1, 9.9)])  # behind the north wall
    assert np.all(unknown[_cells(4.05, 9.9, -0.45, 0.45)])  # corridor beyond range
    assert np.all(unknown[_cells(2.1, 9.9, 0.6, 1.95)])  # behind the corridor's north wall
    # No free cell beyond the walls anywhere.
    rows, cols = np.nonzero(free)
    x, y = SPEC.cell_to_world(rows, cols)
    inside_room = (np.abs(x) < 2.0) & (np.abs(y) < 2.0)
    inside_corridor = (x > 2.0) & (x < 4.0) & (np.abs(y) < 0.5)
    assert np.all(inside_room | inside_corridor)


def test_exactly_one_frontier_at_the_corridor_end(scanned: FinderMaps) -> None:
    found = scanned.frontiers(Pose2D(0.0, 0.0, 0.0))
    assert len(found) == 1
    f = found[0]
    assert f.x_m == pytest.approx(3.85, abs=0.1) and f.y_m == pytest.approx(0.0, abs=0.05)
    assert f.distance_m == pytest.approx(math.hypot(f.x_m, f.y_m))
    x, y = SPEC.cell_to_world(f.cells_rc[:, 0], f.cells_rc[:, 1])
    assert np.all((x > 3.5) & (x < 4.0) & (np.abs(y) < 0.5))
    assert 18 <= f.size_cells <= 30  # the 1 m wide corridor's cross-section at 5 cm, plus the arc's bend
