"""Stuck detection and recovery behaviours as a small state machine (no simulator needed).

Progress = the remaining path length dropping by ``min_progress_m`` below its best value, or the
robot getting ``progress_travel_m`` away from where progress was last seen (a path replanned at
every map update may never shorten by much between replans, while the robot drives on). No
progress for ``stuck_timeout_s``, or a bumper press, starts the next behaviour of ``sequence``
(by default clear-and-replan -> rotate -> back up); the Navigator replans after each. After
``max_recoveries`` behaviours without progress the goal is given up.

Before that, a controller held back by unseen space for ``look_after_s`` (or still held when the
stall timer runs out) turns to look at it (``LOOK``, up to ``max_looks`` times between progress):
a turn of a second or two where a stall timer and a full rotation would take ten.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Callable
from dataclasses import dataclass

from finder.errors import ConfigError
from finder.geometry import wrap_angle
from finder.types import OdometryReading, VelocityCommand

FACING_RAD = 0.15  # a turn to face something ends within this of it


def turn_to_face(heading_error_rad: float, speed_radps: float) -> VelocityCommand | None:
    """An in-place turn toward a heading ``heading_error_rad`` away; None once within FACING_RAD."""
    if abs(heading_error_rad) <= FACING_RAD:
        return None
    return VelocityCommand(0.0, math.copysign(speed_radps, heading_error_rad))


class RecoveryMode(enum.Enum):
    NONE = "none"
    CLEAR = "clear"  # one tick: ask the mapper to forget obstacles near the robot, then replan
    ROTATE = "rotate"
    BACK_UP = "back_up"
    LOOK = "look"  # turn to face unseen space that holds the controller back


@dataclass(frozen=True)
class RecoveryConfig:
    stuck_timeout_s: float = 6.0
    min_progress_m: float = 0.1
    progress_travel_m: float = 0.3
    rotate_rad: float = 2.0 * math.pi
    rotate_speed_radps: float = 0.8
    back_up_m: float = 0.2
    back_up_speed_mps: float = 0.1
    behaviour_timeout_s: float = 10.0
    max_recoveries: int = 4
    clear_radius_m: float = 1.0
    look_after_s: float = 1.0
    max_looks: int = 2
    sequence: tuple[RecoveryMode, ...] = (RecoveryMode.CLEAR, RecoveryMode.ROTATE, RecoveryMode.BACK_UP)

    def __post_init__(self) -> None:
        if not self.sequence or RecoveryMode.NONE in self.sequence:
            raise ConfigError("RecoveryConfig.sequence needs at least one behaviour and no NONE")
        if self.max_looks < 0 or self.look_after_s < 0.0:
            raise ConfigError(f"RecoveryConfig.max_looks and look_after_s must be >= 0, got {self.max_looks}, "
                              f"{self.look_after_s}")
        if self.max_recoveries < 0:
            raise ConfigError(f"RecoveryConfig.max_recoveries must be >= 0, got {self.max_recoveries}")
        positive = ("stuck_timeout_s", "progress_travel_m", "rotate_speed_radps", "back_up_speed_mps",
                    "behaviour_timeout_s")
        for name in positive:
            if not getattr(self, name) > 0.0:
                raise ConfigError(f"RecoveryConfig.{name} must be positive, got {getattr(self, name)}")


@dataclass(frozen=True)
class RecoveryOutput:
    mode: RecoveryMode
    command: VelocityCommand | None  # None: the local controller drives
    request_clear: bool = False
    request_replan: bool = False
    gave_up: bool = False


class RecoveryMachine:
    def __init__(self, config: RecoveryConfig | None = None) -> None:
        self.config = config or RecoveryConfig()
        self.reset(0.0)

    def reset(self, now_s: float) -> None:
        """A new goal or a new path: forget progress history and the recovery count."""
        self._best_remaining_m = math.inf
        self._last_progress_s = now_s
        self._attempts = 0
        self._mode = RecoveryMode.NONE
        self._mode_start_s = now_s
        self._turned_rad = 0.0
        self._last_yaw: float | None = None
        self._start_xy = (0.0, 0.0)
        self._face_yaw: float | None = None
        self._anchor_xy: tuple[float, float] | None = None  # where progress was last seen
        self._held_since_s: float | None = None
        self._looks = 0

    def rebase(self) -> None:
        """The path changed: measure progress against the new remaining length from now on,
        keeping the stuck timer and the recovery count."""
        self._best_remaining_m = math.inf

    @property
    def attempts(self) -> int:
        return self._attempts

    def update(
        self,
        odom: OdometryReading,
        remaining_m: float,
        now_s: float,
        look_at: Callable[[], float | None] | None = None,
        held_bearing_rad: float | None = None,
    ) -> RecoveryOutput:
        """One tick. ``look_at``: the bearing of the trouble (e.g. unseen space on the path), asked
        only when a behaviour starts; a back-up that is not a bumper reaction first turns to face
        it, so that backing away brings it out of the Kinect's 0.8 m blind zone and into view.
        ``held_bearing_rad``: the bearing of unseen space holding the controller back this tick."""
        if self._mode is not RecoveryMode.NONE:
            return self._continue(odom, now_s)
        here = (odom.pose.x_m, odom.pose.y_m)
        if self._anchor_xy is None:
            self._anchor_xy = here
        travelled = math.dist(here, self._anchor_xy) >= self.config.progress_travel_m
        if math.isinf(self._best_remaining_m) and not travelled:  # fresh baseline (new path)
            self._best_remaining_m = remaining_m
        elif travelled or remaining_m < self._best_remaining_m - self.config.min_progress_m:
            self._best_remaining_m = remaining_m
            self._last_progress_s = now_s
            self._attempts = 0
            self._looks = 0
            self._anchor_xy = here
        stuck = now_s - self._last_progress_s > self.config.stuck_timeout_s
        if held_bearing_rad is None or odom.bumper_pressed:
            self._held_since_s = None
        elif self._held_since_s is None:
            self._held_since_s = now_s
        held_long = self._held_since_s is not None and now_s - self._held_since_s >= self.config.look_after_s
        if held_bearing_rad is not None and (held_long or stuck) and self._looks < self.config.max_looks:
            self._looks += 1
            self._held_since_s = None
            self._face_yaw = held_bearing_rad
            return self._begin(RecoveryMode.LOOK, odom, now_s)
        if not (stuck or odom.bumper_pressed):
            return RecoveryOutput(RecoveryMode.NONE, None)
        if self._attempts >= self.config.max_recoveries:
            return RecoveryOutput(RecoveryMode.NONE, VelocityCommand(0.0, 0.0), gave_up=True)
        sequence = self.config.sequence
        mode = RecoveryMode.BACK_UP if odom.bumper_pressed else sequence[self._attempts % len(sequence)]
        self._attempts += 1
        self._face_yaw = None if odom.bumper_pressed or look_at is None else look_at()
        return self._begin(mode, odom, now_s)

    def _begin(self, mode: RecoveryMode, odom: OdometryReading, now_s: float) -> RecoveryOutput:
        self._mode_start_s = now_s
        if mode is RecoveryMode.CLEAR:
            self._end(now_s)
            return RecoveryOutput(mode, VelocityCommand(0.0, 0.0), request_clear=True, request_replan=True)
        self._mode = mode
        self._turned_rad = 0.0
        self._last_yaw = odom.pose.yaw_rad
        self._start_xy = (odom.pose.x_m, odom.pose.y_m)
        return self._continue(odom, now_s)

    def _continue(self, odom: OdometryReading, now_s: float) -> RecoveryOutput:
        c = self.config
        if self._mode is RecoveryMode.ROTATE:
            if self._last_yaw is not None:
                self._turned_rad += abs(wrap_angle(odom.pose.yaw_rad - self._last_yaw))
            self._last_yaw = odom.pose.yaw_rad
            done = self._turned_rad >= c.rotate_rad
            cmd = VelocityCommand(0.0, c.rotate_speed_radps)
        elif self._face_yaw is not None and (
            turn := turn_to_face(wrap_angle(self._face_yaw - odom.pose.yaw_rad), c.rotate_speed_radps)
        ) is not None:
            done, cmd = False, turn
            self._start_xy = (odom.pose.x_m, odom.pose.y_m)  # the back-up is measured from where the turn ends
        elif self._mode is RecoveryMode.LOOK:
            done, cmd = True, VelocityCommand(0.0, 0.0)
        else:
            self._face_yaw = None
            moved = math.hypot(odom.pose.x_m - self._start_xy[0], odom.pose.y_m - self._start_xy[1])
            done = moved >= c.back_up_m
            cmd = VelocityCommand(-c.back_up_speed_mps, 0.0)
        if done or now_s - self._mode_start_s > c.behaviour_timeout_s:
            mode = self._mode
            self._end(now_s)
            # after a look the map has changed, and the path is replanned if that blocked it
            return RecoveryOutput(mode, VelocityCommand(0.0, 0.0), request_replan=mode is not RecoveryMode.LOOK)
        return RecoveryOutput(self._mode, cmd)

    def abort(self, now_s: float) -> RecoveryOutput:
        """End the running behaviour early (e.g. backing up would hit something); replan."""
        mode = self._mode
        self._end(now_s)
        return RecoveryOutput(mode, VelocityCommand(0.0, 0.0), request_replan=True)

    def _end(self, now_s: float) -> None:
        self._mode = RecoveryMode.NONE
        self._anchor_xy = None  # a back-up's own travel is not progress
        self._last_progress_s = now_s
        self._best_remaining_m = math.inf
