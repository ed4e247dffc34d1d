"""Draw ``flat.pgm`` / ``flat.yaml`` (a map_server map) and ``flat_rooms.yaml`` beside this file.

A hand-drawn 9 m x 7 m flat at 0.05 m/cell (200 x 160 pixels): living room, kitchen, bedroom,
bathroom and study behind 0.2 m outer and 0.1 m inner walls, 0.8-0.9 m doorways, a 0.3 m pillar
in the living room and a few stray free pixels outside (as a SLAM map has). Run it again to
regenerate the files: ``python worlds/maps/make_flat.py``.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import yaml

HERE = Path(__file__).resolve().parent
RESOLUTION_M = 0.05
SIZE_PX = (200, 160)  # width, height
ORIGIN = (-0.5, -0.5, 0.0)  # the lower-left pixel's corner in the map frame
FREE, OCCUPIED, UNKNOWN = 254, 0, 205
# Rooms as (type, x0, y0, x1, y1): metres from the image's lower-left corner, on wall centre lines.
ROOMS = (
    ("living room", 0.4, 0.4, 5.55, 4.45),
    ("kitchen", 5.55, 0.4, 9.6, 3.45),
    ("bedroom", 0.4, 4.45, 4.45, 7.6),
    ("bathroom", 4.45, 4.45, 6.65, 7.6),
    ("study", 6.65, 3.45, 9.6, 7.6),
)
# Doorways as (axis of the wall, wall centre, from, to): "x" walls run along x at y = centre.
DOORS = (("y", 5.55, 2.0, 2.9), ("x", 4.45, 2.4, 3.3), ("x", 4.45, 4.65, 5.45), ("x", 3.45, 7.4, 8.3),
         ("y", 6.65, 5.0, 5.8))


def draw() -> np.ndarray:
    """The image in map orientation (row 0 = min y); flipped when written."""
    width, height = SIZE_PX
    grid = np.full((height, width), UNKNOWN, np.uint8)

    def box(x0: float, y0: float, x1: float, y1: float, value: int) -> None:
        c0, c1 = round(x0 / RESOLUTION_M), round(x1 / RESOLUTION_M)
        r0, r1 = round(y0 / RESOLUTION_M), round(y1 / RESOLUTION_M)
        grid[r0:r1, c0:c1] = value

    box(0.3, 0.3, 9.7, 7.7, OCCUPIED)  # the outer walls' outer faces
    for _, x0, y0, x1, y1 in ROOMS:  # floors inside 0.1 m inner walls (0.2 m against the outside)
        box(x0 + (0.1 if x0 < 0.5 else 0.05), y0 + (0.1 if y0 < 0.5 else 0.05),
            x1 - (0.1 if x1 > 9.5 else 0.05), y1 - (0.1 if y1 > 7.5 else 0.05), FREE)
    for axis, centre, lo, hi in DOORS:
        if axis == "x":
            box(lo, centre - 0.05, hi, centre + 0.05, FREE)
        else:
            box(centre - 0.05, lo, centre + 0.05, hi, FREE)
    box(1.5, 2.0, 1.8, 2.3, OCCUPIED)  # a pillar
    rng = np.random.default_rng(7)
    for _ in range(12):  # stray free pixels seen through the windows
        r, c = int(rng.integers(0, 5)), int(rng.integers(0, width))
        grid[r, c] = FREE
    return grid


def main() -> None:
    cv2.imwrite(str(HERE / "flat.pgm"), draw()[::-1])
    meta = {"image": "flat.pgm", "mode": "trinary", "resolution": RESOLUTION_M, "origin": list(ORIGIN),
            "negate": 0, "occupied_thresh": 0.65, "free_thresh": 0.196}
    (HERE / "flat.yaml").write_text(yaml.safe_dump(meta, sort_keys=False, default_flow_style=None), encoding="utf-8")
    ox, oy, _ = ORIGIN
    rooms = [{"id": room_type.replace(" ", "_"), "type": room_type,
              "polygon": [[round(x + ox, 3), round(y + oy, 3)] for x, y in ((x0, y0), (x1, y0), (x1, y1), (x0, y1))]}
             for room_type, x0, y0, x1, y1 in ROOMS]
    text = yaml.safe_dump(rooms, sort_keys=False, default_flow_style=None)
    (HERE / "flat_rooms.yaml").write_text("# Labelled rooms of flat.yaml (map metres), for --rooms-file.\n" + text,
                                          encoding="utf-8")


if __name__ == "__main__":
    main()
