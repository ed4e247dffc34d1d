"""ROS ``map_server`` maps (a YAML file beside a PGM/PNG image): read into an occupancy grid, write
from a World. Pure numpy/cv2/yaml; the World import lives in :mod:`worlds.rosmap.world`.

Reading follows ROS 1 ``map_server`` (``image_loader.cpp``) and ROS 2 ``nav2_map_server``
(``map_io.cpp``); where the two differ, ROS 2 is followed:

* YAML keys ``image`` (relative to the YAML file's folder unless absolute), ``resolution``
  (m/cell), ``origin`` [x, y, yaw] (the pose of the lower-left corner of the lower-left pixel),
  ``negate`` (0/1), ``occupied_thresh``, ``free_thresh`` (all required) and ``mode``
  (``trinary`` by default, ``scale`` or ``raw``). Other keys are errors.
* A pixel's shade s in [0, 1] is its value over the image's maximum (255, 65535, or a PGM's
  ``maxval``); colour pixels average their colour channels, and in trinary mode the alpha
  channel (255 = opaque) is averaged in as well, as map_server does. Occupancy p = 1 - s, or s
  with ``negate``. Trinary: p > occupied_thresh -> 100, p < free_thresh -> 0, else -1 (unknown).
  Scale: the same, but an intermediate p keeps rint(100 (p - free) / (occupied - free)), and a
  pixel that is not fully opaque is unknown. Raw: round(255 s) when it lies in 0..100, else
  unknown (ROS 2 ignores ``negate`` in raw mode; ROS 1 applied it).
* The image's first row is the top of the map (max y): the grid here has row 0 at the bottom
  (``finder.mapping.grid.GridSpec``). An origin yaw that is a multiple of 90 deg turns the grid
  exactly (the result stays axis-aligned); any other yaw is an error (rooms must be axis-aligned,
  and much of the ROS stack ignores the yaw anyway).

Bounds: at most ``MAX_CELLS_PER_SIDE`` = 4000 cells and ``MAX_EXTENT_M`` = 350 m per side (the
largest World a world file may hold, ``worlds.limits``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from reprlib import repr as quote  # bounded: a message quotes what it refuses
from typing import Any

import cv2
import numpy as np
import yaml
from numpy.typing import NDArray

from finder.errors import FinderError
from finder.mapping.grid import FREE, OCCUPIED, UNKNOWN, GridSpec, OccupancyGrid
from finder.numbers import finite_number
from worlds.model import Room, World
from worlds.occupancy import structure_mask

MAX_CELLS_PER_SIDE = 4000
MAX_EXTENT_M = 350.0  # as worlds.limits.MAX_EXTENT_M: the largest world a file may hold
MODES = ("trinary", "scale", "raw")
REQUIRED_KEYS = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh")
OPTIONAL_KEYS = ("mode",)
# Pixel values map_saver writes in trinary mode, and thresholds that read them back.
PIXEL_OCCUPIED, PIXEL_FREE, PIXEL_UNKNOWN = 0, 254, 205
SAVE_OCCUPIED_THRESH, SAVE_FREE_THRESH = 0.65, 0.196  # 205 -> p = 0.19608: unknown, not free


class RosMapError(FinderError, ValueError):
    """A ROS map (YAML, image, rooms or objects file) that is malformed or unusable; names the field."""


@dataclass(frozen=True)
class MapMeta:
    """The map YAML's contents, checked."""

    yaml_path: Path
    image_path: Path
    resolution_m: float
    origin: tuple[float, float, float]  # x_m, y_m, yaw_rad
    negate: bool
    occupied_thresh: float
    free_thresh: float
    mode: str = "trinary"


@dataclass(frozen=True)
class RosMap:
    """A map as map_server would publish it: ``grid`` holds -1 / 0..100 with row 0 at min y."""

    meta: MapMeta
    grid: OccupancyGrid

    @property
    def free(self) -> NDArray[np.bool_]:
        """Cells map_server publishes as 0: the only cells a World treats as floor."""
        return np.asarray(self.grid.data == FREE)


def _number(data: dict[str, Any], key: str, where: Path) -> float:
    value = finite_number(data[key])
    if value is None:
        raise RosMapError(f"{where}: '{key}' must be a finite number, got {quote(data[key])}")
    return value


def read_map_yaml(path: Path) -> MapMeta:
    """Parse and check a map_server YAML file (see the module docstring)."""
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as error:
        raise RosMapError(f"cannot read map file {path}: {error.strerror}") from error
    except yaml.YAMLError as error:
        raise RosMapError(f"map file {path} is not valid YAML: {error}") from error
    if not isinstance(data, dict):
        raise RosMapError(f"{path}: a map file must be a mapping with keys {', '.join(REQUIRED_KEYS)}")
    missing = [k for k in REQUIRED_KEYS if k not in data]
    if missing:
        raise RosMapError(f"{path}: missing key(s) {', '.join(missing)}")
    unknown = sorted(str(k) for k in data if k not in REQUIRED_KEYS + OPTIONAL_KEYS)
    if unknown:
        raise RosMapError(f"{path}: unknown key(s) {', '.join(unknown)} (known: "
                          f"{', '.join(REQUIRED_KEYS + OPTIONAL_KEYS)})")
    image = data["image"]
    if not isinstance(image, str) or not image.strip():
        raise RosMapError(f"{path}: 'image' must name the image file, got {quote(image)}")
    resolution = _number(data, "resolution", path)
    if resolution <= 0.0:
        raise RosMapError(f"{path}: 'resolution' must be positive (metres per cell), got {resolution}")
    origin = data["origin"]
    if (not isinstance(origin, list) or len(origin) != 3
            or any(finite_number(v) is None for v in origin)):
        raise RosMapError(f"{path}: 'origin' must be three finite numbers [x, y, yaw], got {quote(origin)}")
    negate = data["negate"]
    if not isinstance(negate, bool | int) or negate not in (0, 1):
        raise RosMapError(f"{path}: 'negate' must be 0 or 1, got {quote(negate)}")
    occupied, free = _number(data, "occupied_thresh", path), _number(data, "free_thresh", path)
    for key, value in (("occupied_thresh", occupied), ("free_thresh", free)):
        if not 0.0 <= value <= 1.0:
            raise RosMapError(f"{path}: '{key}' must lie in [0, 1], got {value}")
    if free >= occupied:
        raise RosMapError(f"{path}: 'free_thresh' ({free}) must be below 'occupied_thresh' ({occupied})")
    mode = data.get("mode", "trinary")
    if mode not in MODES:
        raise RosMapError(f"{path}: 'mode' must be one of {', '.join(MODES)}, got {quote(mode)}")
    image_path = Path(image) if Path(image).is_absolute() else path.parent / image
    return MapMeta(path, image_path, resolution, (float(origin[0]), float(origin[1]), float(origin[2])),
                   bool(negate), occupied, free, str(mode))


def _header_size(path: Path) -> tuple[int, int, int | None] | None:
    """(width, height, PGM maxval or None) from a PNG or PGM header; None for other formats."""
    with path.open("rb") as f:
        head = f.read(512)
    if head[:8] == b"\x89PNG\r\n\x1a\n" and len(head) >= 24:
        return int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big"), None
    if head[:2] in (b"P5", b"P2"):
        text = b"\n".join(line.split(b"#")[0] for line in head[2:].split(b"\n"))
        fields = text.split()
        if len(fields) >= 3 and all(t.isdigit() for t in fields[:3]):
            return int(fields[0]), int(fields[1]), int(fields[2])
    return None


def _check_size(meta: MapMeta, width: int, height: int) -> None:
    res = meta.resolution_m
    if max(width, height) > MAX_CELLS_PER_SIDE or max(width, height) * res > MAX_EXTENT_M:
        raise RosMapError(f"{meta.image_path}: image {width} x {height} cells at {res} m is too large (at most "
                          f"{MAX_CELLS_PER_SIDE} cells and {MAX_EXTENT_M:.0f} m per side)")


def read_image(meta: MapMeta) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """(shade in [0, 1], fully opaque) per pixel, in image order (row 0 = top)."""
    path = meta.image_path
    if not path.is_file():
        raise RosMapError(f"{meta.yaml_path}: 'image' file {path} does not exist")
    header = _header_size(path)
    if header is not None:
        _check_size(meta, header[0], header[1])
    pixels = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if pixels is None or pixels.size == 0 or pixels.ndim not in (2, 3) or pixels.dtype not in (np.uint8, np.uint16):
        raise RosMapError(f"{meta.yaml_path}: 'image' file {path} is not a readable 8/16-bit PGM or PNG image")
    _check_size(meta, pixels.shape[1], pixels.shape[0])
    maxval = header[2] if header is not None and header[2] else (255 if pixels.dtype == np.uint8 else 65535)
    values = pixels.astype(np.float64) / float(maxval)
    if values.ndim == 2:
        return np.clip(values, 0.0, 1.0), np.ones(values.shape, bool)
    channels = values.shape[2]
    if channels not in (2, 4):  # no alpha channel
        return np.clip(values[..., :3].mean(axis=2), 0.0, 1.0), np.ones(values.shape[:2], bool)
    colour = values[..., :-1]
    opaque = pixels[..., -1] == maxval
    # Trinary mode averages the alpha (opaque = maximum) in with the colours, as map_server does.
    shade = values.mean(axis=2) if meta.mode == "trinary" else colour.mean(axis=2)
    return np.clip(shade, 0.0, 1.0), opaque


def occupancy_values(shade: NDArray[np.float64], opaque: NDArray[np.bool_], meta: MapMeta) -> NDArray[np.int8]:
    """map_server's cell values (-1, 0..100) of pixel shades, in the same (image) order."""
    if meta.mode == "raw":
        raw = np.rint(shade * 255.0)
        return np.where((raw >= 0) & (raw <= 100), raw, UNKNOWN).astype(np.int8)
    occ = shade if meta.negate else 1.0 - shade
    if meta.mode == "scale":  # intermediate shades keep a value in 0..100
        ratio = np.clip((occ - meta.free_thresh) / (meta.occupied_thresh - meta.free_thresh), 0.0, 1.0)
        out = np.rint(ratio * 100.0).astype(np.int8)
    else:
        out = np.full(shade.shape, UNKNOWN, np.int8)
    out[occ > meta.occupied_thresh] = OCCUPIED
    out[occ < meta.free_thresh] = FREE
    if meta.mode == "scale":
        out[~opaque] = UNKNOWN  # a pixel that is not fully opaque is unknown in scale mode
    return out


def _quarter_turns(meta: MapMeta) -> int:
    turns = meta.origin[2] / (math.pi / 2)
    if abs(turns - round(turns)) > 1e-6:
        raise RosMapError(f"{meta.yaml_path}: 'origin' yaw {meta.origin[2]} rad is not a multiple of 90 deg "
                          "(only those keep the rooms axis-aligned)")
    return round(turns) % 4


def grid_from_image(values: NDArray[np.int8], meta: MapMeta) -> OccupancyGrid:
    """Flip image rows (top row = max y) and apply a quarter-turn origin yaw exactly."""
    data = values[::-1]  # row 0 = the image's last row = the map's lower edge
    h, w = data.shape
    res, (ox, oy, _) = meta.resolution_m, meta.origin
    k = _quarter_turns(meta)
    c, s = [(1, 0), (0, 1), (-1, 0), (0, -1)][k]
    corners = [(c * u - s * v, s * u + c * v) for u in (0, w * res) for v in (0, h * res)]
    x0, y0 = ox + min(p[0] for p in corners), oy + min(p[1] for p in corners)
    spec = GridSpec(x0, y0, res, w if k % 2 else h, h if k % 2 else w)
    rows, cols = np.mgrid[0:spec.height_cells, 0:spec.width_cells]
    x, y = spec.cell_to_world(rows, cols)
    u = c * (x - ox) + s * (y - oy)  # back into the map's own (unturned) frame
    v = -s * (x - ox) + c * (y - oy)
    j, i = GridSpec(0.0, 0.0, res, h, w).world_to_cell(u, v)
    return OccupancyGrid(spec, np.ascontiguousarray(data[np.clip(j, 0, h - 1), np.clip(i, 0, w - 1)]))


def read_ros_map(yaml_path: Path) -> RosMap:
    """Read a map_server map: YAML, then its image, into map_server's occupancy values."""
    meta = read_map_yaml(yaml_path)
    _quarter_turns(meta)
    shade, opaque = read_image(meta)
    return RosMap(meta, grid_from_image(occupancy_values(shade, opaque, meta), meta))


# -- export ---------------------------------------------------------------------------------------
def export_spec(world: World, resolution_m: float = 0.05, pad_m: float = 0.3) -> GridSpec:
    """A grid covering the world plus ``pad_m``, with its origin on a multiple of the resolution."""
    x0, y0, x1, y1 = world.bounds
    gx0 = math.floor((x0 - pad_m) / resolution_m) * resolution_m
    gy0 = math.floor((y0 - pad_m) / resolution_m) * resolution_m
    return GridSpec.from_bounds(round(gx0, 9), round(gy0, 9), x1 + pad_m, y1 + pad_m, resolution_m)


def world_to_ros_map(world: World, resolution_m: float = 0.05) -> tuple[NDArray[np.uint8], dict[str, Any]]:
    """The world's structure as a trinary map_server image (row 0 = top) and YAML mapping.

    Walls (with door openings cut out) are 0 (occupied), floor inside rooms 254 (free), the rest
    205 (unknown). Objects are NOT drawn: the map is the building, as a SLAM map of the empty
    house would be. The YAML's ``image`` is left empty for the caller (``save_ros_map`` fills it).
    """
    spec = export_spec(world, resolution_m)
    free = ~structure_mask(world, spec)
    everywhere = Room("all", "hallway", ((spec.origin_x_m, spec.origin_y_m), (spec.max_x_m, spec.origin_y_m),
                                         (spec.max_x_m, spec.max_y_m), (spec.origin_x_m, spec.max_y_m)))
    walls = structure_mask(World((everywhere,), world.walls, world.doors, ()), spec)
    image = np.full(spec.shape, PIXEL_UNKNOWN, np.uint8)
    image[walls] = PIXEL_OCCUPIED
    image[free] = PIXEL_FREE
    meta = {"image": "", "mode": "trinary", "resolution": resolution_m,
            "origin": [spec.origin_x_m, spec.origin_y_m, 0.0], "negate": 0,
            "occupied_thresh": SAVE_OCCUPIED_THRESH, "free_thresh": SAVE_FREE_THRESH}
    return np.ascontiguousarray(image[::-1]), meta


def save_ros_map(world: World, yaml_path: Path, resolution_m: float = 0.05) -> Path:
    """Write ``yaml_path`` and a binary PGM beside it (same stem); returns the PGM's path."""
    yaml_path = Path(yaml_path)
    image, meta = world_to_ros_map(world, resolution_m)
    pgm = yaml_path.with_suffix(".pgm")
    if not cv2.imwrite(str(pgm), image):
        raise RosMapError(f"cannot write map image {pgm}")
    meta["image"] = pgm.name
    yaml_path.write_text(yaml.safe_dump(meta, sort_keys=False, default_flow_style=None), encoding="utf-8")
    return pgm
