"""Render one real Sweet Home 3D asset in an empty room with the simulated Kinect (test helper).

Needs pybullet, the Debian package ``sweethome3d-furniture`` and the worlds asset converter.
"""

from __future__ import annotations

import math

import numpy as np
import pybullet as pb

from finder.geometry import R_BODY_OPTICAL, make_transform, rot_z
from twin.kinect import Kinect, KinectCapture, KinectConfig
from twin.scenery import add_empty_room
from twin.sim import SimConfig, Simulation
from worlds.assets.cache import AssetCache
from worlds.assets.spec import AssetSpec


def spawn_asset(sim: Simulation, cache: AssetCache, spec: AssetSpec, x_m: float, yaw_rad: float) -> int:
    asset = cache.get(spec)
    cid = sim.client_id
    visuals = [
        pb.createVisualShape(pb.GEOM_MESH, fileName=str(p.mesh_path), rgbaColor=p.rgba, physicsClientId=cid)
        for p in asset.parts
    ]
    n = len(visuals) - 1
    return int(
        pb.createMultiBody(
            baseMass=0.0, baseVisualShapeIndex=visuals[0], basePosition=(x_m, 0.0, 0.0),
            baseOrientation=pb.getQuaternionFromEuler((0.0, 0.0, yaw_rad)),
            linkMasses=[0.0] * n, linkCollisionShapeIndices=[-1] * n, linkVisualShapeIndices=visuals[1:],
            linkPositions=[(0.0, 0.0, 0.0)] * n, linkOrientations=[(0.0, 0.0, 0.0, 1.0)] * n,
            linkInertialFramePositions=[(0.0, 0.0, 0.0)] * n,
            linkInertialFrameOrientations=[(0.0, 0.0, 0.0, 1.0)] * n, linkParentIndices=[0] * n,
            linkJointTypes=[pb.JOINT_FIXED] * n, linkJointAxis=[(0.0, 0.0, 1.0)] * n, physicsClientId=cid,
        )
    )  # fmt: skip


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
        R = rot_z(0.0) @ _pitch(pitch_rad) @ R_BODY_OPTICAL
        T = make_transform(R, (0.0, 0.0, camera_z_m))
        return kinect.capture(T, 0.0), body


def _pitch(pitch_rad: float) -> np.ndarray:
    c, s = math.cos(pitch_rad), math.sin(pitch_rad)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])  # about y: positive tilts the view down
