"""What a results row records about where it came from: the configuration's hash and the code's version.

``config_hash`` is 16 hex digits of SHA-256 over a configuration's canonical JSON (every field, the
episode's seeds and world included): equal hashes, equal episodes. A new config field or a changed
default changes every hash, so a run is resumed by the code that started it (or started again).
``code_version`` is the package version and, in a git checkout, the commit (``+dirty`` with uncommitted
changes), read once per process.
"""

from __future__ import annotations

import functools
import hashlib
import json
import subprocess
from importlib import metadata
from pathlib import Path
from typing import Any

REPO_ROOT = Path(__file__).resolve().parents[2]


def config_hash(config: Any) -> str:
    """A world file counts by its name (its content by ``world.digest`` where the run records one), and a
    detector's weights file by its name and content, so a checkout, dataset, results folder or weights
    file moved to another machine still resumes, and other weights at the same path do not."""
    from twin.config_files import to_mapping

    mapping = to_mapping(config)
    world = mapping.get("world") if isinstance(mapping, dict) else None
    if isinstance(world, dict) and world.get("file"):
        world["file"] = Path(world["file"]).name
    perception = mapping.get("perception") if isinstance(mapping, dict) else None
    if isinstance(perception, dict) and perception.get("yolo_weights"):
        perception["yolo_weights"] = file_identity(Path(perception["yolo_weights"]))
    canonical = json.dumps(mapping, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(canonical.encode("utf-8")).hexdigest()[:16]


def file_identity(path: Path) -> str:
    """``name:sha256[:16]`` of a file's content (``name:missing`` if it cannot be read)."""
    try:
        stat = path.stat()
    except OSError:
        return f"{path.name}:missing"
    return f"{path.name}:{_file_digest(path, stat.st_size, stat.st_mtime_ns)}"


@functools.cache
def _file_digest(path: Path, size: int, mtime_ns: int) -> str:  # size and mtime: a rewritten file is read again
    with path.open("rb") as handle:
        return hashlib.file_digest(handle, "sha256").hexdigest()[:16]


@functools.cache
def code_version() -> str:
    try:
        version = metadata.version("finder-twin")
    except metadata.PackageNotFoundError:
        version = "unknown"
    commit = _git("rev-parse", "--short=12", "HEAD")
    if commit is None:
        return version
    dirty = _git("status", "--porcelain", "--untracked-files=no")
    return f"{version}+g{commit}{'.dirty' if dirty else ''}"


def _git(*args: str) -> str | None:
    if not (REPO_ROOT / ".git").exists():
        return None
    try:
        done = subprocess.run(["git", "-C", str(REPO_ROOT), *args], capture_output=True, text=True, timeout=10,
                              check=True)
    except (OSError, subprocess.SubprocessError):
        return None
    return done.stdout.strip()
