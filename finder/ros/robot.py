"""The :class:`finder.robot.Robot` Protocol over ROS: a real TurtleBot2, or the served twin.

One robot, two transports, chosen by the address (:class:`finder.ros.robot_config.RosRobotConfig`):
``ws://HOST:PORT`` is a rosbridge v2 server (:mod:`finder.ros.bridge`, a ROS 1 robot), ``ros2`` is the
ROS 2 graph itself over DDS (:mod:`finder.ros.dds`). Both carry the same dict messages, read and
written by :mod:`finder.ros.messages`; over DDS each topic has the QoS of :mod:`finder.ros.qos`.

:class:`RosRobot` subscribes to the robot's odometry, bumper, Kinect, camera info, tf and clock
(:class:`finder.ros.topics.RosTopics`), keeps the latest of each, and the method's calls read them.
Time is the robot's: the latest ``/clock`` if one is published, else the latest odometry stamp.

- ``capture`` returns the newest RGB image no older than ``max_frame_age_s`` (robot clock), with
  the depth image stamped nearest to it (within ``rgb_depth_tolerance_s``), posed by the odometry
  interpolated at its stamp composed with the camera mount from tf (``base_footprint`` -> the
  image's frame; the TurtleBot2's default with a warning if tf has not given it within
  ``tf_timeout_s`` of connecting). It waits up to ``message_timeout_s`` for such a frame.
- ``command_velocity`` clips and stores; ``tick`` publishes the stored command once (every control
  period carries a command: the Kobuki and the served twin stop a robot whose commands stop), then
  waits until the robot clock has advanced by ``control_period_s`` since the previous tick.
- The watchdog publishes a zero velocity if neither was called for ``watchdog_s``.
- Lockstep (``finder serve --lockstep``): the served twin steps one control period per velocity
  message and then publishes /odom, the camera topics if a frame is due, and /clock. No watchdog;
  ``tick`` waits for the clock to advance; ``odometry`` and ``capture`` take the reading and the frame
  stamped at the current clock (DDS keeps no order between topics: they may come after the clock).

A lost connection makes the next call raise :class:`RobotConnectionError`; ``close`` publishes a
zero velocity and disconnects.
"""

from __future__ import annotations

import contextlib
import math
import threading
import time
import warnings
from collections.abc import Callable, Sequence
from types import TracebackType
from typing import TYPE_CHECKING, Any

import numpy as np

from finder.geometry import FloatArray
from finder.robot import DriveLimits
from finder.ros.bridge import ROS2, RobotConnectionError, RobotTimeoutError, RosbridgeConnection
from finder.ros.qos import topic_qos
from finder.ros.robot_config import RosRobotConfig
from finder.ros.robot_state import FrameParts, Reason, RobotState
from finder.types import STOP, CameraIntrinsics, OdometryReading, Pose2D, RgbdFrame, StopReason, VelocityCommand

if TYPE_CHECKING:
    from finder.ros.dds import Ros2Connection

__all__ = ["RobotConnectionError", "RobotTimeoutError", "RosRobot"]

LOCKSTEP_STAMP_TOLERANCE_S = 1e-4  # a lockstep frame is stamped at the clock (nanosecond stamps)


def connect(config: RosRobotConfig, on_drop: Callable[[], None]) -> RosbridgeConnection | Ros2Connection:
    """The transport the address names: a rosbridge connection, or a ROS 2 participant."""
    if config.url == ROS2:
        from finder.ros.dds import Ros2Connection

        topics = config.topics
        return Ros2Connection(topics.odometry, topics.message_type("odometry"), config.connect_timeout_s, on_drop)
    return RosbridgeConnection(config.url, config.connect_timeout_s, on_drop)


class RosRobot:
    """A robot over rosbridge or ROS 2 (see the module docstring). Use it as a context manager."""

    def __init__(self, config: RosRobotConfig) -> None:
        self.config = config
        mount = None if config.camera_mount is None else np.array(config.camera_mount, dtype=np.float64).reshape(4, 4)
        self._state = RobotState(config.topics, config.odometry_history, mount)
        self._cond = self._state.changed
        self._command = STOP
        self._last_tick_clock_s: float | None = None
        self._last_activity = time.monotonic()
        self._watchdog_fired = False
        self._closed = False
        self._dropped = False
        self._stop_watchdog = threading.Event()
        self._mount_warned = False
        self.last_frame: RgbdFrame | None = None
        self.camera_mount: FloatArray | None = None  # T_base_footprint_camera of the last frame (tf or default)
        self._bridge = connect(config, self._on_drop)
        try:
            self._subscribe()
            self._bridge.await_robot()
        except BaseException:
            self._bridge.close()
            raise
        self._tf_deadline = time.monotonic() + config.tf_timeout_s  # then the default mount may be used
        self._watchdog: threading.Thread | None = None
        if config.effective_watchdog_s is not None:
            self._watchdog = threading.Thread(target=self._watch, name="finder-ros-watchdog", daemon=True)
            self._watchdog.start()

    def _subscribe(self) -> None:
        topics, state, bridge, lockstep = self.config.topics, self._state, self._bridge, self.config.lockstep
        handlers: list[tuple[str, Callable[[dict[str, Any]], None], int]] = [
            ("odometry", state.on_odometry, 0), ("bumper", state.on_bumper, 0),
            ("camera_info", state.on_camera_info, 1), ("rgb", state.on_rgb, 1), ("depth", state.on_depth, 1),
            ("tf_static", state.on_tf_static, 0), ("tf", state.on_tf, 0), ("clock", state.on_clock, 1),
        ]
        for name, handler, queue_length in handlers:
            bridge.subscribe(topics.topic(name), topics.message_type(name), handler, queue_length,
                             qos=topic_qos(name, lockstep, reader=True))
        for name in ("velocity", "found", "status"):
            bridge.advertise(topics.topic(name), topics.message_type(name))

    # -- context manager and connection state ---------------------------------------------------------
    def __enter__(self) -> RosRobot:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()

    @property
    def url(self) -> str:
        return self._bridge.url

    def _on_drop(self) -> None:
        with self._cond:
            self._dropped = True
            self._cond.notify_all()

    def _check_open(self) -> None:
        if self._closed:
            raise RobotConnectionError(f"the robot at {self.url} was closed")
        if self._dropped or not self._bridge.is_connected:
            raise RobotConnectionError(f"the connection to the robot at {self.url} was lost")

    def close(self) -> None:
        """Publish a zero velocity and disconnect (idempotent; never hangs)."""
        if self._closed:
            return
        self._stop_watchdog.set()
        if self._watchdog is not None and self._watchdog is not threading.current_thread():
            self._watchdog.join(timeout=2.0)
        if not self._dropped and self._bridge.is_connected:
            with contextlib.suppress(RobotConnectionError):
                self._publish_velocity(STOP)
        with self._cond:
            self._closed = True
            self._cond.notify_all()
        self._bridge.close()

    def _wait(self, ready: Callable[[], bool], deadline: float) -> bool:
        """Wait (holding the state's lock) until ``ready()`` or the monotonic ``deadline``; a lost connection
        raises. The lock must be held by the caller."""
        while not ready():
            self._check_open()
            remaining = deadline - time.monotonic()
            if remaining <= 0.0:
                return False
            self._cond.wait(min(remaining, 0.25))
        return True

    # -- Robot Protocol --------------------------------------------------------------------------------
    @property
    def control_period_s(self) -> float:
        return self.config.control_period_s

    @property
    def limits(self) -> DriveLimits:
        return self.config.limits

    @property
    def camera_intrinsics(self) -> CameraIntrinsics:
        with self._cond:
            self._check_open()
            deadline = time.monotonic() + self.config.message_timeout_s
            if not self._wait(lambda: self._state.intrinsics is not None, deadline):
                raise self._timeout("camera_info", "is the camera driver running?")
            assert self._state.intrinsics is not None
            return self._state.intrinsics

    def now_s(self) -> float:
        with self._cond:
            self._check_open()
            deadline = time.monotonic() + self.config.message_timeout_s
            if not self._wait(lambda: self._state.clock_s() is not None, deadline):
                raise self._timeout("odometry", "is the base driver running (or /clock published)?")
            clock = self._state.clock_s()
            assert clock is not None
            return clock

    def odometry(self) -> OdometryReading:
        """The latest odometry, no older than ``max_odometry_age_s`` by the robot clock (a robot that
        publishes /clock but whose base driver stalled must not be driven on a frozen pose)."""
        max_age_s = self.config.max_odometry_age_s
        with self._cond:
            self._check_open()
            deadline = time.monotonic() + self.config.message_timeout_s

            def fresh() -> bool:
                latest, clock = self._state.odometry.latest, self._state.clock_s()
                if latest is None or clock is None:
                    return False
                if self.config.lockstep:  # the reading of this step, which may come after the step's clock
                    return latest.stamp_s >= clock - LOCKSTEP_STAMP_TOLERANCE_S
                return clock - latest.stamp_s <= max_age_s + 1e-9

            if not self._wait(fresh, deadline):
                stale = "" if self._state.odometry.latest is None else f" newer than {max_age_s:g} s by the clock"
                raise self._timeout("odometry", f"is the base driver running{stale}?")
            return self._state.reading()

    def capture(self) -> RgbdFrame:
        cfg = self.config
        with self._cond:
            self._check_open()
            deadline = time.monotonic() + cfg.message_timeout_s
            why: list[Reason] = []
            found: list[FrameParts] = []

            def attempt() -> bool:
                why.clear()
                parts = self._frame_parts(why)
                found[:] = [] if parts is None else [parts]
                return bool(found)

            if not self._wait(attempt, deadline):
                missing, hint = why[0] if why else ("no frame", "is the camera driver running?")
                unread = "; ".join(f"{topic}: {error}" for topic, error in self._state.errors.items())
                tail = f" (messages that could not be read: {unread})" if unread else ""
                graph = self._bridge.describe(cfg.topics.rgb)
                raise RobotTimeoutError(f"{missing} within {cfg.message_timeout_s:.1f} s: {hint}{tail}"
                                        + (f" ({graph})" if graph else ""))
            parts = found[0]
        frame = self._state.frame(parts, cfg.min_range_m, cfg.max_range_m)
        self.last_frame, self.camera_mount = frame, parts.T_base_camera
        return frame

    def _frame_parts(self, why: list[Reason]) -> FrameParts | None:
        cfg, topics = self.config, self.config.topics
        clock = self._state.clock_s()
        if clock is None:
            why.append((f"no {topics.odometry} or {topics.clock}", "is the base driver running?"))
            return None
        at = clock if cfg.lockstep else None
        tolerance = LOCKSTEP_STAMP_TOLERANCE_S if cfg.lockstep else cfg.rgb_depth_tolerance_s
        allow_default = time.monotonic() >= self._tf_deadline
        parts = self._state.frame_parts(clock, at, cfg.max_frame_age_s, tolerance, cfg.odometry_tolerance_s,
                                        allow_default, why)
        if parts is not None and parts.default_mount and not self._mount_warned:
            self._mount_warned = True
            warnings.warn(f"no tf from {topics.base_frame} to {parts.frame_id} within {cfg.tf_timeout_s:g} s of "
                          f"connecting to {self.url}: using the TurtleBot2's default camera mount",
                          RuntimeWarning, stacklevel=5)
        return parts

    def command_velocity(self, command: VelocityCommand) -> None:
        limits = self.config.limits
        clipped = VelocityCommand(min(max(command.linear_mps, -limits.max_linear_mps), limits.max_linear_mps),
                                  min(max(command.angular_radps, -limits.max_angular_radps), limits.max_angular_radps))
        if not (math.isfinite(clipped.linear_mps) and math.isfinite(clipped.angular_radps)):
            raise ValueError(f"a velocity command must be finite, got {command}")
        with self._cond:
            self._check_open()
            self._command = clipped
            self._touch()

    @property
    def last_command(self) -> VelocityCommand:
        """The command stored by ``command_velocity`` (after clipping), published at every tick."""
        return self._command

    def tick(self) -> None:
        cfg = self.config
        # lockstep: the clock moves only on our commands, one period per message; any advance is the step
        last = None if cfg.lockstep else self._last_tick_clock_s
        start = self.now_s() if last is None else last
        with self._cond:
            self._check_open()
            self._touch()
        self._publish_velocity(self._command)
        target = start + (cfg.control_period_s / 2.0 if cfg.lockstep else cfg.control_period_s - 1e-6)

        def advanced() -> bool:
            clock = self._state.clock_s()
            return clock is not None and clock >= target

        with self._cond:
            deadline = time.monotonic() + cfg.step_timeout_s
            if not self._wait(advanced, deadline):
                if cfg.lockstep:
                    why = ("it stepped before: did it exit?" if self._last_tick_clock_s is not None
                           else "is it `finder serve --lockstep`?")
                    raise RobotTimeoutError(f"the robot at {self.url} does not step on commands (its clock stayed at "
                                            f"{self._state.clock_s()} s for {cfg.step_timeout_s:g} s): {why}")
                raise RobotTimeoutError(f"the robot clock at {self.url} did not advance by {cfg.control_period_s:g} s "
                                        f"within {cfg.step_timeout_s:g} s: are {cfg.topics.odometry} or "
                                        f"{cfg.topics.clock} still published?")
            now = self._state.clock_s()
            assert now is not None
        planned = start + cfg.control_period_s
        # keep the cadence, but a method slower than a period does not make later ticks catch up
        self._last_tick_clock_s = now if cfg.lockstep or now - planned >= cfg.control_period_s else planned

    # -- what the method declares (the served twin judges it; a real robot ignores it) -----------------
    def report_found(self, label: str, stamp_s: float, pose: Pose2D) -> None:
        from finder.ros.messages import found_message

        self._check_open()
        self._bridge.publish(self.config.topics.found, found_message(label, stamp_s, pose))

    def report_status(self, done: bool, stop_reason: StopReason | str | None, found: Sequence[str],
                      decision_steps: int | None = None, method: str | None = None) -> None:
        from finder.ros.messages import status_message

        self._check_open()
        reason = None if stop_reason is None else str(stop_reason)
        self._bridge.publish(self.config.topics.status, status_message(done, reason, found, decision_steps, method))

    # -- internals -------------------------------------------------------------------------------------
    def _timeout(self, topic_field: str, hint: str) -> RobotTimeoutError:
        topic = self.config.topics.topic(topic_field)
        last_error = self._state.errors.get(topic)
        tail = f" (the last one could not be read: {last_error})" if last_error else ""
        graph = self._bridge.describe(topic)
        tail += f" ({graph})" if graph else ""
        return RobotTimeoutError(f"no {topic} within {self.config.message_timeout_s:.1f} s: {hint}{tail}")

    def _touch(self) -> None:
        self._last_activity = time.monotonic()
        self._watchdog_fired = False

    def _publish_velocity(self, command: VelocityCommand) -> None:
        from finder.ros.messages import twist_message

        self._bridge.publish(self.config.topics.velocity, twist_message(command))

    def _watch(self) -> None:
        """Publish a zero velocity once whenever neither command_velocity nor tick came for ``watchdog_s``."""
        watchdog_s = self.config.effective_watchdog_s
        assert watchdog_s is not None
        while not self._stop_watchdog.wait(min(watchdog_s / 5.0, 0.05)):
            with self._cond:  # decided and sent under the lock: a tick's command cannot slip in between
                due = not self._watchdog_fired and time.monotonic() - self._last_activity >= watchdog_s
                if not due or not self._bridge.is_connected:
                    continue
                self._watchdog_fired = True
                try:
                    self._publish_velocity(STOP)
                except RobotConnectionError:
                    return
