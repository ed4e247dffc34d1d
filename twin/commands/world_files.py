"""``--world``: the commands' way to run in a given world file (or a folder of them) instead of a generated house.

A world file is the ``worlds.io`` JSON format: saved by ``finder world --out``, imported from a ROS map
by ``finder world --from-ros-map``, or written by hand. Every file is read and validated when the
command starts, so a bad one stops it with one sentence before anything runs.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from finder.errors import ConfigError


def add_world_argument(parser: Any, folder: bool = False) -> None:
    what = "a world file (JSON), or a folder of them" if folder else "a world file (JSON)"
    parser.add_argument("--world", type=Path, default=None, metavar="FILE.json" + ("|DIR" if folder else ""),
                        help=f"run in {what} instead of a generated house "
                             "(`finder world --from-ros-map` makes one from your building's map)")


def world_files(path: Path, folder: bool = False) -> list[Path]:
    """The world files at ``path`` (a file, or with ``folder`` the ``*.json`` world files of a folder, sorted),
    each validated; absolute, so pool workers find them wherever they start."""
    from worlds.io import FORMAT_NAME, load_world

    if path.is_dir() and not folder:
        raise ConfigError(f"--world {path} is a folder: this command runs in one world file")
    if path.is_dir():
        files = [p for p in sorted(path.glob("*.json")) if not _other_format(p, FORMAT_NAME)]
        if not files:
            raise ConfigError(f"--world {path}: the folder holds no world file (*.json of format {FORMAT_NAME!r})")
    elif path.is_file():
        files = [path]
    else:
        raise ConfigError(f"--world {path}: no such file or folder")
    for file in files:
        load_world(file)  # WorldFileError names the file and the field
    return [f.resolve() for f in files]


def _other_format(path: Path, format_name: str) -> bool:
    """A JSON file that says it is something else (an episode dataset, a report): skipped in a folder. A file
    that cannot be read as JSON is not skipped: loading it reports what is wrong."""
    from worlds.limits import MAX_FILE_BYTES

    try:
        data = json.loads(path.read_bytes()) if path.stat().st_size <= MAX_FILE_BYTES else None
    except (OSError, ValueError, RecursionError):
        return False
    return isinstance(data, dict) and "format" in data and data["format"] != format_name
