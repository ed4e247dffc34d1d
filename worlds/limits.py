"""The bounds a World (and so a world file) must keep, and the error that says which field broke one.

A world file is user input: a hand-written apartment, a ROS-map import, a file mangled in transit. The
loader and :func:`worlds.validation.validate_world` check every number against these bounds before any
geometry runs, so that no file can make a consumer allocate without limit, loop for hours or meet a
NaN. They are generous for real buildings (the largest ROS maps cover a few hundred metres on a side
and import as thousands of short walls) and tight enough that the work on a world stays bounded:
the ground-truth grid of a world at 5 cm is at most ``MAX_GRID_CELLS`` cells
(:func:`worlds.occupancy.world_grid_spec`).
"""

from __future__ import annotations

from finder.errors import FinderError


class WorldFileError(FinderError, ValueError):
    """A world file or World that is malformed or physically impossible (names the field)."""


MAX_FILE_BYTES = 32 * 1024 * 1024  # a world file's text: 20000 walls take about 4 MB
MAX_COORD_M = 1000.0  # every x or y (room vertices, wall ends, door centres, object poses) in [-1000, 1000] m
MAX_EXTENT_M = 350.0  # the rooms and walls fit in a 350 m square: its 5 cm grid is under MAX_GRID_CELLS
MAX_ROOMS = 200
MAX_WALLS = 20_000  # ROS-map imports make thousands of short walls
MAX_DOORS = 2_000
MAX_OBJECTS = 5_000
MAX_POLYGON_VERTICES = 2_000  # per room
MAX_TOTAL_VERTICES = 20_000  # over all rooms
MIN_SIZE_M = 1e-3  # object extents, wall thickness and length, door width (at most its wall's length): >= 1 mm ...
# A wall's length is the difference of its end coordinates, so a wall whose ends are written 1 mm apart (x 4.376
# to 4.377, as the generator's millimetre-rounded rooms make them) measures 1e-16 m short of MIN_SIZE_M: a length
# short of a bound by less than this is that rounding and meets the bound.
LENGTH_ROUNDING_M = 1e-9
MAX_SIZE_M = 50.0  # ... and an object extent at most 50 m
MAX_WALL_THICKNESS_M = 50.0  # ROS-map imports turn solid blocks into walls as thick as their short side
MAX_HEIGHT_M = 20.0  # wall and door heights, and an object's base z in [0, 20] m
MAX_ABS_YAW_RAD = 1000.0  # beyond that a yaw is a unit mistake (and cos/sin lose their digits)
MAX_ID_CHARS = 200  # ids, room types, categories, asset ids, metadata strings
MAX_NOTES_CHARS = 100_000  # the free-text metadata.notes
MAX_WALL_ROOMS = 2  # a wall has at most one room on each side
WALL_OVERLAP_TOLERANCE_M = 0.01  # an object's footprint may enter a solid wall box by at most 1 cm
MAX_GRID_CELLS = 50_000_000  # a ground-truth grid larger than this is refused, not allocated
