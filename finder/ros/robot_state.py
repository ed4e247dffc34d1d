"""What :class:`finder.ros.robot.RosRobot` knows of its robot: the latest message of every topic, behind one lock.

The ``on_*`` handlers run on the transport's thread: they parse what is cheap (stamps, odometry,
tf, camera info) and keep images raw, then wake the waiting method (``changed``). A message that
cannot be read is dropped and remembered (``errors``), so a timeout can say why nothing usable came.
:meth:`RobotState.frame_parts` picks the parts of a frame under the lock; :meth:`RobotState.frame`
decodes the images outside it.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TypeVar

import numpy as np

from finder.geometry import FloatArray
from finder.ros.buffers import OdometryHistory, OdometrySample, StampedQueue, TransformTree, turtlebot2_camera_mount
from finder.ros.fields import RosMessageError, frame_id, header_stamp_s
from finder.ros.messages import (
    PRESSED,
    bumper_bearing_rad,
    bumper_state,
    camera_info_to_intrinsics,
    clock_to_s,
    image_to_depth_m,
    image_to_rgb,
    odometry_pose_twist,
    transforms_in,
)
from finder.ros.topics import RosTopics
from finder.types import CameraIntrinsics, OdometryReading, Pose2D, RgbdFrame

RGB_QUEUE = 3  # images kept per stream (raw): enough to pair an RGB with the depth taken next to it
DEPTH_QUEUE = 6
T = TypeVar("T")
Reason = tuple[str, str]  # (what is missing, a hint): "no /camera/rgb/image_raw", "is the camera driver running?"


@dataclass(frozen=True)
class FrameParts:
    """The messages and poses one frame is made of (chosen under the lock, decoded outside it)."""

    stamp_s: float
    rgb_msg: Any
    depth_msg: Any
    intrinsics: CameraIntrinsics
    pose: Pose2D  # odometry at the frame's stamp
    T_base_camera: FloatArray
    frame_id: str
    default_mount: bool


class RobotState:
    """The latest messages of a robot's topics (see the module docstring); ``changed`` is its lock."""

    def __init__(self, topics: RosTopics, odometry_history: int, default_mount: FloatArray | None = None) -> None:
        self.topics = topics
        self.changed = threading.Condition()
        self.odometry = OdometryHistory(odometry_history)
        self.intrinsics: CameraIntrinsics | None = None
        self.errors: dict[str, str] = {}  # topic -> why its last message could not be read
        self._clock_s: float | None = None
        self._bumpers: dict[int, bool] = {}
        self._rgb = StampedQueue(RGB_QUEUE)
        self._depth = StampedQueue(DEPTH_QUEUE)
        self._tf = TransformTree()
        self._default_mount = turtlebot2_camera_mount() if default_mount is None else default_mount
        self._decoded: tuple[Any, Any, np.ndarray, np.ndarray] | None = None  # (rgb msg, depth msg, rgb, depth)

    # -- handlers (the transport's thread) -------------------------------------------------------------
    def _parse(self, topic: str, parse: Callable[[dict[str, Any], str], T], msg: dict[str, Any]) -> T | None:
        """``parse(msg, topic)``, or None with the reason kept in ``errors``."""
        try:
            return parse(msg, topic)
        except RosMessageError as error:
            with self.changed:
                self.errors[topic] = str(error)
            return None

    def _updated(self, topic: str) -> None:
        """Called holding the lock after a message of ``topic`` was stored."""
        self.errors.pop(topic, None)
        self.changed.notify_all()

    def _update(self, topic: str, parse: Callable[[dict[str, Any], str], T], msg: dict[str, Any],
                apply: Callable[[T], None]) -> None:
        """Parse ``msg`` (an unreadable one is remembered in ``errors``), then ``apply`` it under the lock."""
        parsed = self._parse(topic, parse, msg)
        if parsed is not None:
            with self.changed:
                apply(parsed)
                self._updated(topic)

    def on_odometry(self, msg: dict[str, Any]) -> None:
        self._update(self.topics.odometry, odometry_pose_twist, msg, lambda p: self.odometry.add(OdometrySample(*p)))

    def on_bumper(self, msg: dict[str, Any]) -> None:
        def store(state: tuple[int, int]) -> None:
            bumper, pressed = state
            self._bumpers[bumper] = pressed == PRESSED

        self._update(self.topics.bumper, bumper_state, msg, store)

    def on_camera_info(self, msg: dict[str, Any]) -> None:
        def store(intrinsics: CameraIntrinsics) -> None:
            self.intrinsics = intrinsics

        self._update(self.topics.camera_info, camera_info_to_intrinsics, msg, store)

    def _on_image(self, topic: str, queue: StampedQueue, msg: dict[str, Any]) -> None:
        def stamp(m: dict[str, Any], name: str) -> float:
            frame_id(m, name)  # checked now: a message without one would fail only at capture
            return header_stamp_s(m, name)

        self._update(topic, stamp, msg, lambda t: queue.add(t, msg))

    def on_rgb(self, msg: dict[str, Any]) -> None:
        self._on_image(self.topics.rgb, self._rgb, msg)

    def on_depth(self, msg: dict[str, Any]) -> None:
        self._on_image(self.topics.depth, self._depth, msg)

    def _on_transforms(self, topic: str, msg: dict[str, Any]) -> None:
        def store(transforms: list[tuple[str, str, FloatArray]]) -> None:
            for parent, child, T in transforms:
                self._tf.set(parent, child, T)

        self._update(topic, transforms_in, msg, store)

    def on_tf(self, msg: dict[str, Any]) -> None:
        self._on_transforms(self.topics.tf, msg)

    def on_tf_static(self, msg: dict[str, Any]) -> None:
        self._on_transforms(self.topics.tf_static, msg)

    def on_clock(self, msg: dict[str, Any]) -> None:
        def store(t_s: float) -> None:
            self._clock_s = t_s

        self._update(self.topics.clock, clock_to_s, msg, store)

    # -- reads (the method's thread, holding ``changed``) ----------------------------------------------
    def clock_s(self) -> float | None:
        """The robot clock: the latest /clock, else the latest odometry stamp, else None."""
        if self._clock_s is not None:
            return self._clock_s
        latest = self.odometry.latest
        return None if latest is None else latest.stamp_s

    def reading(self) -> OdometryReading:
        """The latest odometry with the bumper state (the pressed bumper nearest straight ahead)."""
        latest = self.odometry.latest
        assert latest is not None, "wait for odometry first"
        pressed = sorted((abs(bumper_bearing_rad(b)), bumper_bearing_rad(b)) for b, on in self._bumpers.items() if on)
        return OdometryReading(latest.stamp_s, latest.pose, latest.linear_mps, latest.angular_radps,
                               bool(pressed), pressed[0][1] if pressed else 0.0)

    def frame_parts(
        self, clock_s: float, at_s: float | None, max_age_s: float, tolerance_s: float, odometry_tolerance_s: float,
        allow_default_mount: bool, why: list[Reason],
    ) -> FrameParts | None:
        """The parts of the frame to deliver: the RGB stamped at ``at_s`` (lockstep) or the newest one no older
        than ``max_age_s``, the depth within ``tolerance_s`` of it, the odometry at its stamp and the mount.
        None (with the reason appended to ``why``) while something is missing."""
        t = self.topics
        if self.intrinsics is None:
            why.append((f"no {t.camera_info}", "is the camera driver running?"))
            return None
        if at_s is not None:
            rgb = self._rgb.nearest(at_s, tolerance_s)
            if rgb is None:
                why.append((f"no {t.rgb} stamped at the robot clock {at_s:.3f} s",
                            "does the robot publish a frame at every decision step?"))
                return None
        else:
            rgb = self._rgb.latest
            if rgb is None:
                why.append((f"no {t.rgb}", "is the camera driver running?"))
                return None
            if clock_s - rgb[0] > max_age_s:
                why.append((f"no {t.rgb} newer than {max_age_s:g} s (the newest is {clock_s - rgb[0]:.2f} s old by the "
                            "robot clock)", "is the camera driver running, on the robot's clock?"))
                return None
        stamp_s, rgb_msg = rgb
        depth = self._depth.nearest(stamp_s, tolerance_s)
        if depth is None:
            why.append((f"no {t.depth} within {tolerance_s:g} s of the {t.rgb} stamped {stamp_s:.3f} s",
                        "is depth registration on (the depth_registered stream)?"))
            return None
        pose = self.odometry.pose_at(stamp_s, odometry_tolerance_s)
        if pose is None:
            why.append((f"no {t.odometry} around the frame stamped {stamp_s:.3f} s",
                        "is the base driver running, on the camera's clock?"))
            return None
        image_frame = frame_id(rgb_msg, t.rgb) or t.camera_frame
        mount = self._tf.lookup(t.base_frame, image_frame)
        if mount is None and not allow_default_mount:
            why.append((f"no tf from {t.base_frame} to {image_frame} on {t.tf_static} or {t.tf}",
                        "is robot_state_publisher running?"))
            return None
        default = mount is None
        return FrameParts(stamp_s, rgb_msg, depth[1], self.intrinsics, pose,
                          self._default_mount if mount is None else mount, image_frame, default)

    def frame(self, parts: FrameParts, min_range_m: float, max_range_m: float) -> RgbdFrame:
        """Decode the parts into a frame (depth outside the sensor's range is invalid: 0.0)."""
        cached = self._decoded
        if cached is not None and cached[0] is parts.rgb_msg and cached[1] is parts.depth_msg:
            rgb, depth = cached[2], cached[3]
        else:
            rgb = image_to_rgb(parts.rgb_msg, self.topics.rgb)
            depth = image_to_depth_m(parts.depth_msg, self.topics.depth)
            depth[(depth < min_range_m) | (depth > max_range_m)] = 0.0
            self._decoded = (parts.rgb_msg, parts.depth_msg, rgb, depth)
        intrinsics = parts.intrinsics
        size = (intrinsics.height_px, intrinsics.width_px)
        if rgb.shape[:2] != size or depth.shape != size:
            raise RosMessageError(
                f"{self.topics.rgb} is {rgb.shape[1]}x{rgb.shape[0]} px, {self.topics.depth} {depth.shape[1]}x"
                f"{depth.shape[0]} px and {self.topics.camera_info} {size[1]}x{size[0]} px: the frame needs one size "
                "(the registered depth of the RGB camera)"
            )
        T_world_camera = parts.pose.as_matrix() @ parts.T_base_camera
        return RgbdFrame(parts.stamp_s, rgb, depth, intrinsics, T_world_camera, min_range_m, max_range_m)
