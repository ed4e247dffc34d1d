"""Robot descriptions shipped as package data."""

from __future__ import annotations

from pathlib import Path

ROBOTS_DIR = Path(__file__).resolve().parent


def turtlebot2_urdf() -> Path:
    """Path of the TurtleBot2 (Kobuki base + plates + Kinect) URDF."""
    return ROBOTS_DIR / "turtlebot2" / "turtlebot2.urdf"
