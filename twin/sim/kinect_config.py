"""The simulated Kinect v1's configuration: image size, field of view, range, noise switches and lighting
(:mod:`twin.sim.kinect` renders with it). No pybullet here: the robot door reads its range too."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from finder.errors import ConfigError
from finder.types import CameraIntrinsics

KINECT_HFOV_RAD = math.radians(57.0)
KINECT_VFOV_RAD = math.radians(43.0)


@dataclass(frozen=True)
class RenderLighting:
    """TinyRenderer's light (the EGL plugin uses only ``direction``). ``None``: PyBullet's default. The
    direction points from the scene toward the light, in the world frame; shadows cost a second pass."""

    direction: tuple[float, float, float] | None = None
    ambient: float | None = None
    diffuse: float | None = None
    specular: float | None = None
    shadows: bool = False

    def __post_init__(self) -> None:
        for name in ("ambient", "diffuse", "specular"):
            value = getattr(self, name)
            if value is not None and not 0.0 <= value <= 2.0:
                raise ConfigError(f"RenderLighting.{name} must be in [0, 2], got {value}")
        if self.direction is not None and not any(self.direction):
            raise ConfigError("RenderLighting.direction must not be the zero vector")

    def camera_image_arguments(self) -> dict[str, object]:
        """The keyword arguments of ``pybullet.getCameraImage`` this lighting sets."""
        out: dict[str, object] = {"shadow": int(self.shadows)}
        for key, value in (("lightDirection", self.direction), ("lightAmbientCoeff", self.ambient),
                           ("lightDiffuseCoeff", self.diffuse), ("lightSpecularCoeff", self.specular)):
            if value is not None:
                out[key] = list(value) if isinstance(value, tuple) else value
        return out


@dataclass(frozen=True)
class KinectConfig:
    width_px: int = 640
    height_px: int = 480
    hfov_rad: float = KINECT_HFOV_RAD
    vfov_rad: float = KINECT_VFOV_RAD
    near_mode: bool = False
    axial_noise: bool = True
    lateral_noise_px: float = 0.8  # 0 disables lateral jitter
    quantize_disparity: bool = True
    segmentation: bool = True
    clip_near_m: float = 0.05  # GL clip planes, wider than the valid range
    clip_far_m: float = 12.0
    # Skip drawing bodies in rooms no ray reaches (TinyRenderer only, see twin.sim.occlusion): same image.
    occlusion_culling: bool = True
    lighting: RenderLighting = field(default_factory=lambda: RenderLighting())

    def __post_init__(self) -> None:
        if self.width_px < 8 or self.height_px < 8:
            raise ConfigError(f"Kinect image must be at least 8x8 px, got {self.width_px}x{self.height_px}")
        if not 0.0 < self.clip_near_m < self.min_range_m < self.max_range_m < self.clip_far_m:
            raise ConfigError("Kinect clip planes must enclose the valid depth range")

    @property
    def min_range_m(self) -> float:
        return 0.4 if self.near_mode else 0.8

    @property
    def max_range_m(self) -> float:
        return 3.0 if self.near_mode else 4.0

    @property
    def intrinsics(self) -> CameraIntrinsics:
        return CameraIntrinsics.from_fov(self.width_px, self.height_px, self.hfov_rad, self.vfov_rad)

    def noiseless(self) -> KinectConfig:
        return replace(self, axial_noise=False, lateral_noise_px=0.0, quantize_disparity=False)
