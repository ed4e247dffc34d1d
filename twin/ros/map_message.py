"""The building's occupancy as a ``nav_msgs/OccupancyGrid`` dict: what ``map_server`` would serve from the
map ``finder world --ros-map`` writes (walls occupied, the floor of the rooms free, the rest unknown;
furniture left out, as a SLAM map of the empty house would), in the map frame."""

from __future__ import annotations

from typing import Any

import numpy as np

from finder.mapping.grid import FREE, OCCUPIED, UNKNOWN
from finder.ros.fields import header, stamp_from_s
from worlds.model import World
from worlds.rosmap.map_file import PIXEL_FREE, PIXEL_OCCUPIED, export_spec, world_to_ros_map

MAP_RESOLUTION_M = 0.05


def occupancy_message(world: World, stamp_s: float, frame_id: str, ros2: bool = False,
                      resolution_m: float = MAP_RESOLUTION_M) -> dict[str, Any]:
    """The OccupancyGrid of ``world`` (row 0 at the origin, -1 unknown, 0 free, 100 occupied)."""
    image, _ = world_to_ros_map(world, resolution_m)
    spec = export_spec(world, resolution_m)
    pixels = image[::-1]  # the image's row 0 is its top; the grid's is its origin's
    cells = np.full(pixels.shape, UNKNOWN, np.int8)
    cells[pixels == PIXEL_OCCUPIED] = OCCUPIED
    cells[pixels == PIXEL_FREE] = FREE
    origin = {"position": {"x": spec.origin_x_m, "y": spec.origin_y_m, "z": 0.0},
              "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}}
    info = {"map_load_time": stamp_from_s(stamp_s, ros2), "resolution": resolution_m,
            "width": spec.width_cells, "height": spec.height_cells, "origin": origin}
    return {"header": header(stamp_s, frame_id, ros2), "info": info, "data": cells.ravel().tolist()}
