"""Shipped world files (presets), loaded like any other world file.

``lab``: the Finder paper's real-world building (``lab.json``; ``python -m worlds.presets.lab``
rebuilds it from ``lab.py``, furnished from the real Sweet Home 3D models where installed).
"""

from __future__ import annotations

from pathlib import Path

PRESETS: tuple[str, ...] = ("lab",)
PRESET_DIR = Path(__file__).resolve().parent


def preset_path(name: str) -> Path:
    """The world file of a shipped preset."""
    if name not in PRESETS:
        from worlds.validation import WorldFileError

        raise WorldFileError(f"unknown preset {name!r}; presets: {', '.join(PRESETS)}")
    return PRESET_DIR / f"{name}.json"
