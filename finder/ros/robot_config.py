"""How :class:`finder.ros.robot.RosRobot` reaches and drives a robot: its frozen configuration.

Checked when built (a ``ConfigError`` naming the field), so a robot never connects with a setting it
cannot use. ``finder run --door FILE.yaml`` reads these fields from a file; :mod:`finder.ros.robot`
exports the class beside the robot.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from finder.errors import ConfigError
from finder.robot import DriveLimits
from finder.ros.bridge import ROS2, check_url
from finder.ros.topics import RosTopics


@dataclass(frozen=True)
class RosRobotConfig:
    """How to reach and drive the robot. Times in seconds; ``watchdog_s`` None disables the watchdog
    (it is always off in lockstep). Ranges: the Kinect v1's valid depth (``twin.sim.kinect_config.KinectConfig``)."""

    url: str = "ws://localhost:9090"  # a rosbridge server, or "ros2": the ROS 2 graph of ROS_DOMAIN_ID over DDS
    topics: RosTopics = field(default_factory=RosTopics)
    control_period_s: float = 0.1
    limits: DriveLimits = field(default_factory=DriveLimits)
    lockstep: bool = False
    watchdog_s: float | None = 0.5
    connect_timeout_s: float = 10.0
    message_timeout_s: float = 5.0  # the first odometry, camera info, a fresh frame
    step_timeout_s: float = 5.0  # wall time a tick may wait for the robot clock
    tf_timeout_s: float = 2.0  # after connecting, before the default camera mount is used
    max_frame_age_s: float = 1.0
    max_odometry_age_s: float = 0.5  # against /clock: older odometry is a stalled base driver, not a pose
    rgb_depth_tolerance_s: float = 0.05
    odometry_tolerance_s: float = 0.1  # how far beyond the odometry history a frame may be posed
    odometry_history: int = 400  # readings (8 s of the Kobuki's 50 Hz)
    min_range_m: float = 0.8
    max_range_m: float = 4.0
    camera_mount: tuple[float, ...] | None = None  # T_base_footprint_camera row-major (16); None: TurtleBot2's

    def __post_init__(self) -> None:
        check_url(self.url)
        if self.url == ROS2 and not self.topics.ros2:
            raise ConfigError("RosRobotConfig: a robot reached over ros2 needs topics.ros2 (ROS 2 message types)")
        for name in ("control_period_s", "connect_timeout_s", "message_timeout_s", "step_timeout_s",
                     "max_frame_age_s", "max_odometry_age_s", "rgb_depth_tolerance_s"):
            if not getattr(self, name) > 0.0:
                raise ConfigError(f"RosRobotConfig.{name} must be positive, got {getattr(self, name)}")
        if self.watchdog_s is not None and not self.watchdog_s > 0.0:
            raise ConfigError(f"RosRobotConfig.watchdog_s must be positive or None, got {self.watchdog_s}")
        if self.tf_timeout_s < 0.0 or self.odometry_tolerance_s < 0.0 or self.odometry_history < 2:
            raise ConfigError("RosRobotConfig.tf_timeout_s and odometry_tolerance_s must be >= 0, "
                              "odometry_history >= 2")
        if not 0.0 <= self.min_range_m < self.max_range_m:
            raise ConfigError(f"RosRobotConfig: need 0 <= min_range_m < max_range_m, got "
                              f"{self.min_range_m}, {self.max_range_m}")
        if self.camera_mount is not None and len(self.camera_mount) != 16:
            raise ConfigError("RosRobotConfig.camera_mount must hold the 16 values of a 4x4 transform")

    @property
    def effective_watchdog_s(self) -> float | None:
        return None if self.lockstep else self.watchdog_s
