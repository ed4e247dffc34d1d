"""``finder world``: generate a house (or the ``lab`` preset), save it and draw its plan.

Examples::

    finder world --seed 3 --out house.json --png house.png
    finder world --seed 3 --layout shuffled --rooms living_room,kitchen,bathroom,bedroom --png h.png
    finder world --preset lab --out lab.json --png lab.png
    finder world --load house.json --png house.png
    finder world --credits
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from finder.errors import ConfigError


def register(subparsers: Any) -> None:
    p = subparsers.add_parser("world", help="generate a furnished house or a preset; save JSON and a plan PNG",
                              description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    source = p.add_mutually_exclusive_group()
    source.add_argument("--seed", type=int, help="seed of the generated house")
    source.add_argument("--preset", choices=["lab"], help="a hand-made world (lab: the paper's building)")
    source.add_argument("--load", type=Path, help="read (and validate) an existing world file")
    source.add_argument("--credits", action="store_true", help="show the authors and licenses of converted models")
    p.add_argument("--layout", choices=["semantic", "shuffled"], default="semantic")
    p.add_argument("--rooms", help="comma-separated room types, e.g. living_room,kitchen,bathroom,bedroom")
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


def run(args: argparse.Namespace) -> int:
    from worlds.assets.cache import DEFAULT_CACHE_DIR, format_credits, read_attribution
    from worlds.assets.catalog import DEFAULT_FURNITURE_DIR, load_catalog
    from worlds.generator import GeneratorConfig, generate_world
    from worlds.io import load_world, save_world
    from worlds.plan import save_plan_png
    from worlds.presets.lab import lab_world

    cache_dir = args.cache_dir or DEFAULT_CACHE_DIR
    if args.credits:
        print(f"# {cache_dir / 'ATTRIBUTION.txt'}")
        print(format_credits(read_attribution(cache_dir)), end="")
        return 0
    catalog = load_catalog(args.assets, args.furniture_dir or DEFAULT_FURNITURE_DIR)
    if args.load is not None:
        world = load_world(args.load)
    elif args.preset == "lab":
        world = lab_world(catalog)
    else:
        if args.seed is None:
            raise ConfigError("give --seed N, --preset lab, --load FILE or --credits")
        config = GeneratorConfig(layout=args.layout, room_types=_parse_rooms(args.rooms))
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
