"""``finder world``: generate a house (or the ``lab`` preset, or import a ROS map), save it and draw its plan.

Examples::

    finder world --seed 3 --out house.json --png house.png
    finder world --seed 3 --layout shuffled --rooms living_room,kitchen,bathroom,bedroom --png h.png
    finder world --preset lab --out lab.json --png lab.png
    finder world --load house.json --png house.png
    finder world --from-ros-map worlds/maps/flat.yaml --furnish semantic --out flat.json --png flat.png
    finder world --from-ros-map worlds/maps/flat.yaml --rooms-file worlds/maps/flat_rooms.yaml \\
        --objects my_objects.yaml --furnish none --out flat.json
    finder world --credits

``--from-ros-map`` reads a map_server map (YAML + PGM/PNG): walls from its occupied and unknown
cells, rooms split at its doorways (or the polygons of ``--rooms-file``), furnished by the rules
with ``--seed`` (default 0) unless ``--furnish none``; ``--objects`` adds your own objects. The
formats are described in ``worlds/rosmap/furnish.py``.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING, Any

from finder.errors import ConfigError
from worlds.presets import PRESETS

if TYPE_CHECKING:
    from worlds.assets.catalog import AssetCatalog
    from worlds.model import World


def register(subparsers: Any) -> None:
    p = subparsers.add_parser("world", help="generate a furnished house or a preset; save JSON and a plan PNG",
                              description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    source = p.add_mutually_exclusive_group()
    source.add_argument("--preset", choices=PRESETS, help="a shipped world file (lab: the paper's building)")
    source.add_argument("--load", type=Path, help="read (and validate) an existing world file")
    source.add_argument("--from-ros-map", type=Path, metavar="MAP.yaml",
                        help="import a ROS map_server map (YAML beside a PGM/PNG image) as a world")
    source.add_argument("--credits", action="store_true", help="show the authors and licenses of converted models")
    p.add_argument("--seed", type=int, help="seed of the generated house (or of a ROS map's furniture, default 0)")
    p.add_argument("--layout", choices=["semantic", "shuffled"], default=None,
                   help="furniture by the rules (default) or shuffled at random")
    p.add_argument("--rooms", help="comma-separated room types, e.g. living_room,kitchen,bathroom,bedroom")
    p.add_argument("--rooms-file", type=Path, metavar="ROOMS.yaml",
                   help="with --from-ros-map: labelled room polygons instead of the automatic room split")
    p.add_argument("--furnish", choices=["semantic", "shuffled", "none"], default=None,
                   help="with --from-ros-map: furniture by the rules (default), shuffled, or none")
    p.add_argument("--objects", type=Path, metavar="OBJECTS.yaml",
                   help="with --from-ros-map: your objects (category, x, y, yaw, size, room) to place")
    p.add_argument("--max-door-width", type=float, default=1.3, metavar="M",
                   help="with --from-ros-map: openings up to this width (m) split rooms (default 1.3)")
    p.add_argument("--assets", choices=["auto", "primitive", "sh3d"], default="auto",
                   help="asset library: real Sweet Home 3D models if installed (auto), or primitives")
    p.add_argument("--furniture-dir", type=Path, default=None, help="folder of *.sh3f catalogues")
    p.add_argument("--cache-dir", type=Path, default=None, help="converted-asset cache (holds ATTRIBUTION.txt)")
    p.add_argument("--out", type=Path, help="write the world JSON here")
    p.add_argument("--png", type=Path, help="write a top-down plan PNG here")
    p.set_defaults(func=run)


def _parse_rooms(text: str | None) -> tuple[str, ...] | None:
    if text is None:
        return None
    rooms = tuple(t.strip().replace("_", " ") for t in text.split(",") if t.strip())
    if not rooms:
        raise ConfigError("--rooms: give at least one room type")
    return rooms


def _check_flags(args: argparse.Namespace) -> None:
    """Flags that belong to one source only."""
    if args.seed is not None and (args.preset or args.load or args.credits):
        raise ConfigError("--seed: give it for a generated house or a ROS map, not with --preset/--load/--credits")
    if args.from_ros_map is None:
        only_with_map = (("--rooms-file", args.rooms_file), ("--furnish", args.furnish), ("--objects", args.objects))
        for flag, value in only_with_map:
            if value is not None:
                raise ConfigError(f"{flag}: only with --from-ros-map MAP.yaml")
    elif args.rooms is not None:
        raise ConfigError("--rooms: a ROS map's rooms come from the map, or give labelled polygons with --rooms-file")
    elif args.layout is not None and args.furnish is not None:
        raise ConfigError("--layout: with --from-ros-map say --furnish semantic|shuffled|none instead")


def _from_ros_map(args: argparse.Namespace, catalog: AssetCatalog) -> World:
    from worlds.rosmap.furnish import import_ros_map
    from worlds.rosmap.rooms import SegmentConfig
    from worlds.rosmap.world import ImportConfig

    config = ImportConfig(segment=SegmentConfig(max_door_width_m=args.max_door_width))
    return import_ros_map(args.from_ros_map, args.rooms_file, args.objects, args.furnish or args.layout or "semantic",
                          0 if args.seed is None else args.seed, catalog, config)


def run(args: argparse.Namespace) -> int:
    from worlds.assets.cache import DEFAULT_CACHE_DIR, format_credits, read_attribution
    from worlds.assets.catalog import DEFAULT_FURNITURE_DIR, load_catalog
    from worlds.generator import GeneratorConfig, generate_world
    from worlds.io import load_world, save_world
    from worlds.plan import save_plan_png
    from worlds.presets import preset_path

    _check_flags(args)
    cache_dir = args.cache_dir or DEFAULT_CACHE_DIR
    if args.credits:
        print(f"# {cache_dir / 'ATTRIBUTION.txt'}")
        print(format_credits(read_attribution(cache_dir)), end="")
        return 0
    catalog = load_catalog(args.assets, args.furniture_dir or DEFAULT_FURNITURE_DIR)
    if args.load is not None:
        world = load_world(args.load)
    elif args.preset is not None:
        world = load_world(preset_path(args.preset))
    elif args.from_ros_map is not None:
        world = _from_ros_map(args, catalog)
    else:
        if args.seed is None:
            raise ConfigError("give --seed N, --preset lab, --load FILE, --from-ros-map MAP.yaml or --credits")
        config = GeneratorConfig(layout=args.layout or "semantic", room_types=_parse_rooms(args.rooms))
        world = generate_world(args.seed, config, catalog)
    if args.out:
        save_world(world, args.out)
    if args.png:
        save_plan_png(world, args.png)
    kinds = ", ".join(sorted({r.room_type for r in world.rooms}))
    print(f"{world.metadata.name or 'seed ' + str(world.metadata.seed)}: {len(world.rooms)} rooms ({kinds}), "
          f"{world.area_m2:.1f} m², {len(world.objects)} objects"
          + (f" -> {args.out}" if args.out else "") + (f", plan {args.png}" if args.png else ""))
    return 0
