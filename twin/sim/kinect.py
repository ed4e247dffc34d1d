"""A simulated Kinect v1: registered RGB-D with the sensor's range, noise and quantisation.

Depth comes from the GL depth buffer, converted to z-depth in metres along the optical axis.
Pixels outside the valid range (0.8-4.0 m, near mode 0.4-3.0 m) or without a return are set
to 0.0 (``RgbdFrame`` convention). Noise, each switchable and seeded:
- axial: Gaussian with sigma_z = 0.0012 + 0.0019 (z - 0.4)^2 m (Nguyen, Izadi, Lovell 2012;
  the incidence-angle term is not modelled);
- lateral: each pixel reads the depth of a neighbour displaced by N(0, 0.8 px) in u and v;
- 11-bit disparity quantisation with the widely used Kinect v1 raw-disparity calibration
  z = 1 / (3.3309495161 - 0.0030711016 * raw), which gives ~3 mm steps at 1 m and ~5 cm at 4 m.
Depth is rendered in the RGB optical frame (the driver's "depth_registered" stream).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numba
import numpy as np
import pybullet as pb
from numpy.typing import NDArray

from finder.geometry import FloatArray, invert_transform
from finder.types import RgbdFrame
from twin.sim.kinect_config import KinectConfig
from twin.sim.simulation import Simulation

DISPARITY_A = 3.3309495161  # 1/m
DISPARITY_B = -0.0030711016  # 1/m per raw unit
DISPARITY_MAX_RAW = 2047  # 11 bits
# OpenGL camera axes (x right, y up, z backward) from the optical frame (x right, y down, z forward).
_GL_FROM_OPTICAL = np.diag([1.0, -1.0, -1.0, 1.0])


class RenderHook(Protocol):
    """Called before each render with the true optical pose and the field of view (the occlusion culler)."""

    def before_render(self, T_world_camera: FloatArray, hfov_rad: float, vfov_rad: float) -> None: ...


@dataclass(frozen=True)
class KinectCapture:
    """A frame plus what only a simulator knows: per-pixel body and link ids (-1 = background)."""

    frame: RgbdFrame
    body_ids: NDArray[np.int32]
    link_ids: NDArray[np.int32]
    T_world_camera_true: FloatArray


@numba.njit(cache=True)
def axial_sigma_m(depth_m: NDArray[np.float64] | float) -> NDArray[np.float64] | float:
    """Nguyen et al. (2012) axial noise standard deviation at z-depth ``depth_m`` (array or float)."""
    return 0.0012 + 0.0019 * (depth_m - 0.4) ** 2


@numba.njit(cache=True)
def _disparity_level(depth_m: np.float32) -> np.float32:
    """The depth of the 11-bit raw disparity level nearest to ``depth_m`` (> 0), in float32."""
    one, a, b = np.float32(1.0), np.float32(DISPARITY_A), np.float32(DISPARITY_B)
    raw = min(max(np.rint((one / depth_m - a) / b), np.float32(0.0)), np.float32(DISPARITY_MAX_RAW - 1))
    return one / (a + b * raw)


@numba.njit(cache=True)
def quantize_disparity(depth_m: NDArray[np.float32]) -> NDArray[np.float32]:
    """Round depth to the nearest 11-bit raw disparity level (0 stays 0)."""
    out = np.zeros_like(depth_m)
    for i in range(depth_m.size):
        if depth_m.flat[i] > 0.0:
            out.flat[i] = _disparity_level(depth_m.flat[i])
    return out


def _rounded_normal_table(sigma_px: float) -> NDArray[np.int32]:
    """256 integer offsets whose histogram is round(N(0, sigma)) to the nearest 1/256: an index drawn
    uniformly from 0-255 gives an offset with (nearly) that distribution."""
    if sigma_px <= 0.0:
        return np.zeros(256, dtype=np.int32)
    reach = math.ceil(4.0 * sigma_px) + 1
    k = np.arange(-reach, reach + 1)
    cdf = np.array([0.5 * (1.0 + math.erf((v + 0.5) / (sigma_px * math.sqrt(2.0)))) for v in k])
    edges = np.rint(cdf * 256.0).astype(np.int64)  # offset k[i] takes indices up to edges[i]
    return k[np.searchsorted(edges, np.arange(256), side="right")].astype(np.int32)


class Kinect:
    """Renders the Kinect's view from a given optical-frame pose."""

    def __init__(self, sim: Simulation, config: KinectConfig, rng: np.random.Generator) -> None:
        self.sim = sim
        self.config = config
        self.intrinsics = config.intrinsics
        self._rng = rng
        n, f = config.clip_near_m, config.clip_far_m
        half_w = n * math.tan(config.hfov_rad / 2.0)
        half_h = n * math.tan(config.vfov_rad / 2.0)
        self._projection = pb.computeProjectionMatrix(-half_w, half_w, -half_h, half_h, n, f)
        self._flags = (
            pb.ER_SEGMENTATION_MASK_OBJECT_AND_LINKINDEX if config.segmentation else pb.ER_NO_SEGMENTATION_MASK
        )
        self._jitter_table = _rounded_normal_table(config.lateral_noise_px)
        self.culler: RenderHook | None = None  # set by twin.sim.occlusion.attach_culler
        self._lighting = config.lighting.camera_image_arguments()

    def capture(
        self, T_world_camera_true: FloatArray, stamp_s: float, T_world_camera_reported: FloatArray | None = None
    ) -> KinectCapture:
        """Render from the true optical pose; the frame carries ``T_world_camera_reported`` (default: the truth)."""
        cfg = self.config
        view = _GL_FROM_OPTICAL @ invert_transform(T_world_camera_true)
        if self.culler is not None:
            self.culler.before_render(T_world_camera_true, cfg.hfov_rad, cfg.vfov_rad)
        _, _, rgba, gl_depth, seg = pb.getCameraImage(
            cfg.width_px,
            cfg.height_px,
            viewMatrix=tuple(view.T.reshape(-1)),
            projectionMatrix=self._projection,
            renderer=self.sim.renderer.pybullet_flag,
            flags=self._flags,
            physicsClientId=self.sim.client_id,
            **self._lighting,
        )
        rgb = np.ascontiguousarray(np.reshape(rgba, (cfg.height_px, cfg.width_px, 4))[:, :, :3], dtype=np.uint8)
        depth = self._depth_from_buffer(np.reshape(gl_depth, (cfg.height_px, cfg.width_px)))
        body_ids, link_ids = self._split_segmentation(seg)
        reported = T_world_camera_true if T_world_camera_reported is None else T_world_camera_reported
        frame = RgbdFrame(
            stamp_s=stamp_s,
            rgb=rgb,
            depth_m=depth,
            intrinsics=self.intrinsics,
            T_world_camera=np.array(reported, dtype=np.float64),
            min_range_m=cfg.min_range_m,
            max_range_m=cfg.max_range_m,
        )
        return KinectCapture(frame, body_ids, link_ids, np.array(T_world_camera_true, dtype=np.float64))

    def _depth_from_buffer(self, gl_depth: NDArray[np.floating]) -> NDArray[np.float32]:
        """Metric depth with the noise model, in float32 throughout, compiled (numpy took 2.2 ms a
        frame at 320x240, this 1.4 ms, most of it drawing the normals); the same numbers as numpy's."""
        cfg = self.config
        offsets = _NO_OFFSETS
        if cfg.lateral_noise_px > 0.0:
            offsets = self._rng.integers(0, 256, (2, cfg.height_px, cfg.width_px), dtype=np.uint8)
        d = np.asarray(gl_depth, dtype=np.float32).reshape(cfg.height_px, cfg.width_px)
        z, valid = _jittered_linear_depth(
            d, np.float32(cfg.clip_near_m), np.float32(cfg.clip_far_m), self._jitter_table, offsets
        )
        normals = self._rng.standard_normal(valid, dtype=np.float32) if cfg.axial_noise else _NO_NORMALS
        return _noisy_gated_depth(
            z, normals, np.float32(cfg.min_range_m), np.float32(cfg.max_range_m), cfg.quantize_disparity
        )

    def _split_segmentation(self, seg: object) -> tuple[NDArray[np.int32], NDArray[np.int32]]:
        cfg = self.config
        if not cfg.segmentation:
            empty = np.full((cfg.height_px, cfg.width_px), -1, dtype=np.int32)
            return empty, empty.copy()
        return _split_ids(np.asarray(seg, dtype=np.int32).reshape(cfg.height_px, cfg.width_px))


# -- compiled per-pixel passes ------------------------------------------------------------------
_NO_OFFSETS = np.zeros((0, 0, 0), dtype=np.uint8)
_NO_NORMALS = np.zeros(0, dtype=np.float32)


@numba.njit(cache=True)
def _jittered_linear_depth(
    gl_depth: NDArray[np.float32], near: np.float32, far: np.float32, table: NDArray[np.int32],
    offsets: NDArray[np.uint8],
) -> tuple[NDArray[np.float32], int]:
    """Metric z from the depth buffer (0 where nothing was hit), each pixel read at the neighbour its
    two offset bytes pick through ``table`` (none when ``offsets`` is empty); and the count of hits."""
    h, w = gl_depth.shape
    linear = np.empty((h, w), np.float32)
    for v in range(h):
        for u in range(w):
            d = gl_depth[v, u]
            linear[v, u] = np.float32(0.0) if d >= 1.0 else far * near / (far - (far - near) * d)
    out = linear
    if offsets.shape[0] > 0:
        out = np.empty((h, w), np.float32)
        for v in range(h):
            for u in range(w):
                uu = min(max(u + table[offsets[0, v, u]], 0), w - 1)
                vv = min(max(v + table[offsets[1, v, u]], 0), h - 1)
                out[v, u] = linear[vv, uu]
    hits = 0
    for v in range(h):
        for u in range(w):
            if out[v, u] > 0.0:
                hits += 1
    return out, hits


@numba.njit(cache=True)
def _noisy_gated_depth(
    z: NDArray[np.float32], normals: NDArray[np.float32], min_m: np.float32, max_m: np.float32, quantize: bool
) -> NDArray[np.float32]:
    """In place: axial noise on the hits (one normal each, in raster order; none when ``normals`` is
    empty), 0 outside the valid range, then rounding to the disparity levels and gating again."""
    h, w = z.shape
    k = 0
    for v in range(h):
        for u in range(w):
            x = z[v, u]
            if x > 0.0:
                if normals.shape[0] > 0:
                    x = x + normals[k] * np.float32(axial_sigma_m(np.float64(x)))
                    k += 1
                if x < min_m or x > max_m:
                    x = np.float32(0.0)
                elif quantize:
                    x = _disparity_level(x)
                    if x < min_m or x > max_m:
                        x = np.float32(0.0)
            z[v, u] = x
    return z


@numba.njit(cache=True)
def _split_ids(seg: NDArray[np.int32]) -> tuple[NDArray[np.int32], NDArray[np.int32]]:
    """PyBullet's object-and-link code per pixel -> (body id, link id), -1 for the background."""
    h, w = seg.shape
    body = np.empty((h, w), np.int32)
    link = np.empty((h, w), np.int32)
    for v in range(h):
        for u in range(w):
            s = seg[v, u]
            if s < 0:
                body[v, u] = -1
                link[v, u] = -1
            else:
                body[v, u] = s & 0xFFFFFF
                link[v, u] = (s >> 24) - 1
    return body, link
