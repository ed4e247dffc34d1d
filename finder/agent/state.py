"""The agent's configuration and the typed messages of a decision step: phase, goal, status, found targets,
and the MotionPolicy hook that replaces goal planning (the random walk)."""

from __future__ import annotations

import enum
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

from finder.agent.drive import DriveConfig
from finder.agent.sightings import SightingConfig
from finder.errors import ConfigError
from finder.perception.waypoints import WaypointConfig
from finder.rates import ticks_per
from finder.types import OdometryReading, Pose2D, StopReason, VelocityCommand

XY = tuple[float, float]


@dataclass(frozen=True)
class AgentConfig:
    decision_hz: float = 2.5
    look_around_rad: float = 2.0 * math.pi
    look_around_radps: float = 1.0
    found_distance_m: float = 1.0  # epsilon of IV-D
    # A target's waypoint is approached until the robot is within epsilon less this margin of it (the
    # path ending at a seen cell, the nearest such to the robot), so that the next decision declares it found.
    approach_margin_m: float = 0.05
    min_waypoint_range_m: float = 1.0
    min_target_score: float = 0.5
    near_confirmations: int = 2  # consecutive close sightings that count as found without a track
    goal_change_m: float = 0.3  # a new goal this close to the old one does not restart navigation
    max_decisions_per_goal: int = 75  # give up on a goal after this long (30 s at 2.5 Hz)
    target_reject_radius_m: float = 0.5
    max_goal_retries: int = 5  # goals given up at decision time before the agent reports no frontier
    max_bumps_per_goal: int = 3  # bumper contacts (each backed off and replanned) before a goal is given up
    sequential: bool = False  # one target at a time, in list order (CoW/VLFM/L3MVN adapted to MOS)
    waypoint: WaypointConfig = field(default_factory=WaypointConfig)
    drive: DriveConfig = field(default_factory=DriveConfig)  # the bumper back-off of every control tick
    sightings: SightingConfig = field(default_factory=SightingConfig)  # targets seen beyond the depth range

    def __post_init__(self) -> None:
        for name in ("decision_hz", "look_around_radps", "found_distance_m", "goal_change_m"):
            if not getattr(self, name) > 0.0:
                raise ConfigError(f"AgentConfig.{name} must be positive")
        if self.look_around_rad < 0.0 or self.min_waypoint_range_m < 0.0:
            raise ConfigError("AgentConfig.look_around_rad and min_waypoint_range_m must be >= 0")
        if not 0.0 <= self.approach_margin_m < self.found_distance_m:
            raise ConfigError("AgentConfig.approach_margin_m must be in [0, found_distance_m)")
        if min(self.near_confirmations, self.max_decisions_per_goal, self.max_goal_retries,
               self.max_bumps_per_goal) < 1:
            raise ConfigError(
                "AgentConfig.near_confirmations, max_decisions_per_goal, max_goal_retries, max_bumps_per_goal "
                "must be >= 1"
            )

    def ticks_per_decision(self, control_period_s: float) -> int:
        """Control ticks between decisions; the decision period must be a whole number of them."""
        n = ticks_per(1.0 / control_period_s, self.decision_hz)
        if n is None:
            raise ConfigError(
                f"decision period 1/{self.decision_hz} Hz is not a whole number of {control_period_s} s control ticks"
            )
        return n


class AgentPhase(enum.Enum):
    LOOK_AROUND = "look_around"
    TO_TARGET = "to_target"
    TO_FRONTIER = "to_frontier"
    TO_SIGHTING = "to_sighting"  # to the frontier on the bearing of a target seen beyond the depth range
    POLICY = "policy"  # an injected MotionPolicy drives (the random-walk baseline)
    DONE = "done"


@dataclass(frozen=True)
class Goal:
    kind: AgentPhase  # TO_TARGET, TO_SIGHTING or TO_FRONTIER
    xy_m: XY
    label: str = ""  # the target's label for TO_TARGET and TO_SIGHTING


@dataclass(frozen=True)
class AgentStatus:
    """What one decision step did (the agent's belief; the evaluator judges separately)."""

    decision_index: int
    phase: AgentPhase
    goal: Goal | None
    found_now: tuple[str, ...]
    remaining: tuple[str, ...]
    stop_reason: StopReason | None
    n_frontiers: int

    @property
    def done(self) -> bool:
        return self.phase is AgentPhase.DONE


@dataclass(frozen=True)
class FoundTarget:
    label: str
    stamp_s: float
    robot_pose: Pose2D  # odometry pose when it was declared found


class MotionPolicy(Protocol):
    """Replaces goal planning: one velocity command per control tick (the random-walk baseline)."""

    def command(self, odom: OdometryReading, dt_s: float) -> VelocityCommand: ...

    def interrupt(self) -> None:
        """The current action is abandoned (the bumper was hit; the agent backs off first)."""
        ...


TargetSwitchHook = Callable[[str], None]  # called with the new current target in sequential mode
