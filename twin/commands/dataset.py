"""``finder dataset``: make or inspect an episode dataset (the fixed episodes of a benchmark).

Examples::

    finder dataset --show houses-v1-semantic
    finder dataset --make houses-v2 --layout shuffled --val 100 --test 500 --out my-houses.json
    finder dataset --make my-building --world buildings/ --episodes 20 --split test --out mine.json

``finder bench --dataset FILE`` runs a dataset's episodes; see ``twin.trials.dataset``.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from finder.errors import ConfigError
from twin.commands.perception_options import add_assets_argument
from twin.commands.world_files import add_world_argument


def register(subparsers: Any) -> None:
    p = subparsers.add_parser("dataset", help="make or inspect an episode dataset (fixed val/test episodes)",
                              description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    action = p.add_mutually_exclusive_group(required=True)
    action.add_argument("--show", metavar="NAME|FILE", help="summarise a dataset (a shipped name or a file)")
    action.add_argument("--make", metavar="NAME", help="draw a new dataset with this name")
    p.add_argument("--layout", choices=["semantic", "shuffled"], default="semantic")
    p.add_argument("--val", type=int, default=100, help="episodes of the val split (houses 0, 1, ...)")
    p.add_argument("--test", type=int, default=200, help="episodes of the test split (houses 10000, 10001, ...)")
    p.add_argument("--targets", type=int, default=3, help="targets per episode (K)")
    add_world_argument(p, folder=True)
    p.add_argument("--episodes", type=int, default=10, help="with --world: episodes in each world file")
    p.add_argument("--split", choices=["val", "test"], default="test", help="with --world: the split they form")
    p.add_argument("--out", type=Path, help="where --make writes the dataset")
    add_assets_argument(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from twin.commands.world_files import world_files
    from twin.config_files import override
    from twin.episode.config import EpisodeConfig
    from twin.trials.dataset import load_dataset, make_dataset, make_world_dataset, save_dataset

    if args.show:
        dataset = load_dataset(args.show)
        print(f"{dataset.name}: layout {dataset.layout}, {dataset.assets} furniture")
        for split, episodes in dataset.splits.items():
            seeds = [e.world_seed for e in episodes]
            named = {e.world_file for e in episodes if e.world_file is not None}
            where = f"{len(named)} world files" if named else f"houses {min(seeds)}-{max(seeds)}"
            print(f"  {split}: {len(episodes)} episodes, {where}, K = {sorted({len(e.targets) for e in episodes})}")
        return 0
    if args.out is None:
        raise ConfigError("--make needs --out FILE")
    if min(args.val, args.test) < 0 or args.val + args.test < 1 or args.targets < 1:
        raise ConfigError("--val and --test must be >= 0 (one of them > 0) and --targets >= 1")
    if args.world is not None:
        if args.episodes < 1:
            raise ConfigError("--episodes must be >= 1")
        files = world_files(args.world, folder=True)
        dataset, skipped = make_world_dataset(args.make, files, args.split, args.episodes, args.out.parent,
                                              args.targets)
    else:
        sizes = {split: n for split, n in (("val", args.val), ("test", args.test)) if n > 0}
        if args.assets == "auto":
            raise ConfigError("--assets auto names whatever this machine has installed; a dataset records primitive "
                              "or sh3d")
        base = EpisodeConfig() if args.assets is None else override(EpisodeConfig(), {"world.assets": args.assets})
        dataset, skipped = make_dataset(args.make, args.layout, sizes, args.targets, base)
    for line in skipped:
        print(f"skipped {line}")
    save_dataset(dataset, args.out)
    print(f"wrote {args.out}: " + ", ".join(f"{s} {len(e)}" for s, e in dataset.splits.items()))
    return 0
