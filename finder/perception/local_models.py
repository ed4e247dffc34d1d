"""Helpers shared by the adapters that load user-supplied weights from a local path.

Nothing here downloads: every loader passes ``local_files_only=True`` and first checks that the
path exists, so a missing model is a :class:`WeightsNotFoundError` naming the path.
"""

from __future__ import annotations

import importlib
from pathlib import Path
from types import ModuleType

from finder.errors import FinderError
from finder.perception.detector import WeightsNotFoundError


def require_path(path: Path | str, what: str) -> Path:
    p = Path(path)
    if not p.exists():
        raise WeightsNotFoundError(f"{what} weights not found at {p} (give a local path; nothing is downloaded)")
    return p


def require_module(name: str, extra: str) -> ModuleType:
    """Import an optional library or raise a FinderError saying which package provides it."""
    try:
        return importlib.import_module(name)
    except ImportError as exc:
        raise FinderError(f"this adapter needs the optional package {extra!r} ({name} could not be imported)") from exc
