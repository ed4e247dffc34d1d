"""Top-down plan of a World as a PNG: rooms coloured and labelled, walls, doors, object footprints."""

from __future__ import annotations

from pathlib import Path

from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Polygon

from worlds.model import World
from worlds.occupancy import object_footprint
from worlds.walls import wall_boxes

ROOM_COLOURS: dict[str, str] = {
    "living room": "#f4d7a1", "lounge": "#f1c6a6", "kitchen": "#c9e4c5", "dining room": "#f7e3b5",
    "bedroom": "#c8d8f0", "bathroom": "#bfe6ea", "study": "#e2d1f0", "hallway": "#e6e6e6",
}


def _draw_walls(ax: Axes, world: World) -> None:
    for wall in world.walls:
        for box in wall_boxes(wall, [d for d in world.doors if d.wall_id == wall.wall_id]):
            if box.is_lintel:  # the opening stays visible from above
                continue
            ax.add_patch(Polygon(box.corners(), closed=True, facecolor="#333333", edgecolor="none", zorder=3))
    for door in world.doors:
        ax.plot(door.center_x_m, door.center_y_m, marker="o", markersize=3, color="#b03030", zorder=4)


def save_plan_png(world: World, path: Path, dpi: int = 110) -> None:
    x0, y0, x1, y1 = world.bounds
    scale = 0.55
    fig = Figure(figsize=(max(4.0, (x1 - x0) * scale), max(4.0, (y1 - y0) * scale)))
    FigureCanvasAgg(fig)  # a private canvas: no pyplot, no global backend switch
    ax = fig.add_subplot()
    for room in world.rooms:
        ax.add_patch(Polygon(room.polygon, closed=True, facecolor=ROOM_COLOURS.get(room.room_type, "#dddddd"),
                             edgecolor="none", zorder=1))
        cx = sum(p[0] for p in room.polygon) / len(room.polygon)
        cy = sum(p[1] for p in room.polygon) / len(room.polygon)
        ax.text(cx, cy, f"{room.room_type}\n{room.area_m2:.1f} m²", ha="center", va="center", fontsize=9,
                color="#555555", alpha=0.8, zorder=2, weight="bold")
    _draw_walls(ax, world)
    for obj in world.objects:
        on_top = obj.support_id is not None
        ax.add_patch(Polygon(object_footprint(obj), closed=True, facecolor="#ffffff" if on_top else "#8fa3b8",
                             edgecolor="#203040", linewidth=0.6, alpha=0.9, zorder=6 if on_top else 5))
        ax.text(obj.pose.x_m, obj.pose.y_m, obj.category, ha="center", va="center", fontsize=5, zorder=7)
    meta = world.metadata
    title = meta.name or f"seed {meta.seed}"
    ax.set_title(f"{title} ({meta.layout}) - {len(world.rooms)} rooms, {world.area_m2:.1f} m², "
                 f"{len(world.objects)} objects", fontsize=9)
    ax.set_xlim(x0 - 0.2, x1 + 0.2)
    ax.set_ylim(y0 - 0.2, y1 + 0.2)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
