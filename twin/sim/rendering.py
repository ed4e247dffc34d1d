"""Off-screen renderer selection: the EGL plugin when it loads (Mesa here), else TinyRenderer."""

from __future__ import annotations

import importlib.util
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Literal

import pybullet as pb

from finder.errors import ConfigError
from twin.sim.sim_config import RendererChoice


@dataclass(frozen=True)
class Renderer:
    """The renderer a simulation uses, as chosen and reported."""

    name: Literal["egl", "tiny"]
    pybullet_flag: int
    plugin_id: int  # -1 when no plugin is loaded
    reason: str

    def unload(self, client_id: int) -> None:
        if self.plugin_id >= 0:
            with _quiet_native_output():
                pb.unloadPlugin(self.plugin_id, physicsClientId=client_id)


@contextmanager
def _quiet_native_output() -> Iterator[None]:
    """Silence what native code prints on the process's stdout/stderr (the EGL plugin's banner)."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        yield
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)


def _load_egl(client_id: int) -> int:
    spec = importlib.util.find_spec("eglRenderer")
    if spec is None or spec.origin is None:
        return -1
    with _quiet_native_output():
        return int(pb.loadPlugin(spec.origin, "_eglRendererPlugin", physicsClientId=client_id))


def select_renderer(client_id: int, choice: RendererChoice = "auto") -> Renderer:
    """Load the EGL plugin if asked or possible; fall back to TinyRenderer under ``auto``."""
    if choice not in ("auto", "egl", "tiny"):
        raise ConfigError(f"renderer must be 'auto', 'egl' or 'tiny', got {choice!r}")
    if choice == "tiny":
        return Renderer("tiny", pb.ER_TINY_RENDERER, -1, "TinyRenderer requested")
    plugin_id = _load_egl(client_id)
    if plugin_id >= 0:
        return Renderer("egl", pb.ER_BULLET_HARDWARE_OPENGL, plugin_id, "EGL plugin loaded")
    if choice == "egl":
        raise ConfigError("the EGL renderer plugin did not load (no EGL/Mesa on this machine); use 'tiny'")
    return Renderer("tiny", pb.ER_TINY_RENDERER, -1, "EGL plugin unavailable; using TinyRenderer")
