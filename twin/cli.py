"""The ``finder`` command: one entry point, one module per subcommand (imported lazily)."""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from finder.errors import FinderError

# Each module defines ``register(subparsers)`` that adds its parser and sets ``func``.
COMMAND_MODULES: tuple[str, ...] = (
    "twin.commands.demo",
    "twin.commands.world",
    "twin.commands.bench",
    "twin.commands.dataset",
    "twin.commands.rehearse",
    "twin.commands.config",
    "twin.commands.view",
    "twin.commands.serve",
    "twin.commands.run",
    "twin.commands.topics",
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="finder", description="Finder multi-object search and its PyBullet digital twin."
    )
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except FinderError as error:
        print(f"finder: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("finder: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
