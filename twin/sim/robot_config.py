"""The simulated TurtleBot2's configuration: drive limits, wheels, traction, caster contact, odometry noise and
its Kinect (:class:`twin.sim.robot.TurtleBot2` is built from it). No pybullet here."""

from __future__ import annotations

from dataclasses import dataclass, field

from finder.errors import ConfigError
from finder.robot import DriveLimits
from twin.sim.kinect_config import KinectConfig
from twin.sim.odometry import OdometryNoiseConfig, WheelGeometry


@dataclass(frozen=True)
class TurtleBot2Config:
    limits: DriveLimits = field(default_factory=DriveLimits)
    wheels: WheelGeometry = field(default_factory=WheelGeometry)
    # Per-wheel torque at the wheel. With ~6 kg on two wheels and rubber on a hard floor
    # (mu ~ 1) traction saturates near 1 N m, so this is the traction limit, not the gearbox's.
    max_wheel_torque_nm: float = 1.5
    wheel_friction: float = 1.0
    # The casters' floor contact is a stiff spring (N/m, N s/m), not a rigid constraint. The Kobuki's
    # drive wheels are sprung and always carry it; with four rigid contacts flush on the floor (as
    # kobuki_description places them) the solver may put the whole weight on the frictionless casters,
    # and the wheels then spin without load: in val house 12 (Finder+, after a graze at decision 440)
    # 38.6 N sat on the casters, 0 N on the wheels, for 520 decisions in place. As springs the casters
    # take only what their sinking gives them, so the wheels carry the rest; at 1e5 N/m the back caster
    # sinks 0.05 mm at rest (0.02 deg of pitch).
    caster_contact_stiffness: float = 1.0e5
    caster_contact_damping: float = 500.0
    odometry_noise: OdometryNoiseConfig = field(default_factory=OdometryNoiseConfig)
    kinect: KinectConfig = field(default_factory=KinectConfig)

    def __post_init__(self) -> None:
        if self.max_wheel_torque_nm <= 0.0:
            raise ConfigError(f"max_wheel_torque_nm must be positive, got {self.max_wheel_torque_nm}")
        if not (self.caster_contact_stiffness > 0.0 and self.caster_contact_damping > 0.0):
            raise ConfigError("caster_contact_stiffness and caster_contact_damping must be positive")
