"""What a results row records about where it came from: the configuration's hash and the code's version.

``config_hash`` is 16 hex digits of SHA-256 over a configuration's canonical JSON (every field, the
episode's seeds and world included): equal hashes, equal episodes. ``code_version`` is the package
version and, in a git checkout, the commit (``+dirty`` with uncommitted changes), read once per process.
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
    from twin.config_files import to_mapping

    canonical = json.dumps(to_mapping(config), sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(canonical.encode("utf-8")).hexdigest()[:16]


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
                              check=True)  # fmt: skip
    except (OSError, subprocess.SubprocessError):
        return None
    return done.stdout.strip()
