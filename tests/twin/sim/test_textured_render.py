"""A textured Sweet Home 3D part spawned by the builder renders with its texture (PyBullet DIRECT)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pybullet as pb
import pytest
from numpy.typing import NDArray

from finder.errors import ConfigError
from tests.worlds.assets.test_convert_textures import SPEC, write_catalogue
from twin.sim.sim_config import SimConfig
from twin.sim.simulation import Simulation
from twin.sim.world_builder import BuilderConfig, spawn_world
from worlds.assets.cache import AssetCacheConfig
from worlds.assets.catalog import AssetCatalog
from worlds.model import ObjectPose, PlacedObject, Room, World

pytestmark = pytest.mark.sim


def _one_panel_world() -> World:
    room = Room("r0", "bedroom", ((-2.0, -2.0), (2.0, -2.0), (2.0, 2.0), (-2.0, 2.0)))
    panel = PlacedObject("panel-0", SPEC.category, SPEC.asset_id, ObjectPose(0.0, 0.0, 0.0), SPEC.size_m, "r0")
    return World((room,), (), (), (panel,))


def _front_view(sim: Simulation, body: int) -> tuple[NDArray[np.int64], NDArray[np.bool_]]:
    """RGB from 1.5 m in front of the panel (its front faces -y), and the panel's pixels."""
    view = pb.computeViewMatrix((0.0, -1.5, 0.45), (0.0, 0.0, 0.45), (0.0, 0.0, 1.0))
    projection = pb.computeProjectionMatrixFOV(45.0, 4.0 / 3.0, 0.05, 10.0)
    _, _, rgba, _, seg = pb.getCameraImage(160, 120, view, projection, renderer=sim.renderer.pybullet_flag,
                                           physicsClientId=sim.client_id)
    rgb = np.reshape(np.asarray(rgba, dtype=np.int64), (120, 160, 4))[:, :, :3]
    return rgb, (np.reshape(np.asarray(seg), (120, 160)) & 0xFFFFFF) == body


@pytest.mark.parametrize("renderer", ["tiny", "egl"])
def test_a_textured_part_shows_both_halves_of_its_texture(tmp_path: Path, renderer: str) -> None:
    write_catalogue(tmp_path / "furniture")  # the panel: a quad whose texture is red left, blue right
    config = BuilderConfig("sh3d", AssetCacheConfig(tmp_path / "cache", tmp_path / "furniture"))
    try:
        sim = Simulation(SimConfig(renderer="egl" if renderer == "egl" else "tiny"))
    except ConfigError:
        pytest.skip("the EGL renderer plugin does not load here")
    with sim:
        spawned = spawn_world(_one_panel_world(), sim.client_id, config, AssetCatalog((SPEC,)))
        assert spawned.real_asset_count == 1
        rgb, mask = _front_view(sim, spawned.body_by_instance["panel-0"])
    r, g, b = (rgb[:, :, c] for c in range(3))
    red = mask & (r > 2 * b + 30) & (r > 2 * g + 30)
    blue = mask & (b > 2 * r + 30) & (b > 2 * g + 30)
    assert mask.sum() > 1000
    assert red.sum() > 0.3 * mask.sum() and blue.sum() > 0.3 * mask.sum()  # one mean colour would be purple
    columns = np.nonzero(mask)[1]
    assert np.nonzero(red)[1].mean() < columns.mean() < np.nonzero(blue)[1].mean()  # not mirrored
