"""Render one real Sweet Home 3D asset in an empty room with the simulated Kinect (test helper).

Needs pybullet, the Debian package ``sweethome3d-furniture`` and the worlds asset converter.
"""

from __future__ import annotations

import numpy as np
import pybullet as pb

from finder.geometry import R_BODY_OPTICAL, make_transform, rot_y
from twin.sim.kinect import Kinect, KinectCapture
from twin.sim.kinect_config import KinectConfig
from twin.sim.scenery import add_empty_room
from twin.sim.sim_config import SimConfig
from twin.sim.simulation import Simulation
from twin.sim.world_builder import static_parts_body
from worlds.assets.cache import AssetCache
from worlds.assets.spec import AssetSpec


def spawn_asset(sim: Simulation, cache: AssetCache, spec: AssetSpec, x_m: float, yaw_rad: float) -> int:
    cid = sim.client_id
    visuals = [
        pb.createVisualShape(pb.GEOM_MESH, fileName=str(p.mesh_path), rgbaColor=p.rgba, physicsClientId=cid)
        for p in cache.get(spec).parts
    ]
    return static_parts_body(cid, visuals, (x_m, 0.0, 0.0), yaw_rad)


def render_asset(
    spec: AssetSpec,
    cache: AssetCache,
    distance_m: float,
    yaw_rad: float,
    camera_z_m: float = 0.3,
    pitch_rad: float = 0.0,
    width_px: int = 640,
    height_px: int = 480,
) -> tuple[KinectCapture, int]:
    """One noise-free capture of the asset ``distance_m`` ahead of a camera looking along +x."""
    with Simulation(SimConfig(renderer="tiny")) as sim:
        add_empty_room(sim, 2.0 * distance_m + 4.0, 6.0)
        body = spawn_asset(sim, cache, spec, distance_m, yaw_rad)
        config = KinectConfig(width_px=width_px, height_px=height_px).noiseless()
        kinect = Kinect(sim, config, np.random.default_rng(0))
        R = rot_y(pitch_rad) @ R_BODY_OPTICAL  # about y: positive tilts the view down
        T = make_transform(R, (0.0, 0.0, camera_z_m))
        return kinect.capture(T, 0.0), body
