"""The robot as the method sees it in an episode, and the truth the evaluator keeps on the side.

:class:`EvaluatedRobot` implements :class:`finder.robot.Robot` and nothing more: a method handed it
cannot reach the true pose, the segmentation or the simulator. The truth of the episode goes to
two records: :class:`EpisodeTruth` (the true pose at every control tick, for the evaluator only)
and :class:`DeliveredFrames` (the segmentation of the frame the method was given last, all the
ground-truth detector holds).

Perception latency: with ``perception_latency_s > 0`` a capture returns the newest frame taken at
least that long ago (a remote GPU's answer arrives late), posed where the robot was then.
"""

from __future__ import annotations

from collections import deque
from typing import TYPE_CHECKING, Protocol

import numpy as np
from numpy.typing import NDArray

from finder.errors import ConfigError
from finder.robot import DriveLimits
from finder.types import CameraIntrinsics, Detection, OdometryReading, Pose2D, RgbdFrame, VelocityCommand

if TYPE_CHECKING:  # the simulator only as types: the ground-truth detector loads without it
    from twin.sim.kinect import KinectCapture
    from twin.sim.robot import TurtleBot2


class EpisodeTruth:
    """The evaluator's record of an episode: the true pose at every control tick."""

    def __init__(self, robot: TurtleBot2) -> None:
        self._t0_s = robot.now_s()
        self._control_period_s = robot.control_period_s
        self.true_path: list[Pose2D] = [robot.ground_truth_pose()]  # one pose per control tick

    def true_pose_at(self, stamp_s: float) -> Pose2D:
        """The true pose at robot time ``stamp_s`` (the tick boundary at or before it)."""
        k = int((stamp_s - self._t0_s) / self._control_period_s + 1e-6)
        return self.true_path[min(max(k, 0), len(self.true_path) - 1)]


class DeliveredFrames:
    """The capture whose frame the method received last: its frame and its per-pixel body ids."""

    def __init__(self) -> None:
        self.last_capture: KinectCapture | None = None

    @property
    def last_frame(self) -> RgbdFrame | None:
        return None if self.last_capture is None else self.last_capture.frame

    def body_ids(self, frame: RgbdFrame) -> NDArray[np.int32]:
        """Per-pixel body ids of a frame the method received (the last one: detectors run on the newest)."""
        capture = self.last_capture
        if capture is None or capture.frame.stamp_s != frame.stamp_s:
            raise ConfigError(f"no segmentation for the frame stamped {frame.stamp_s:.3f} s: the ground-truth "
                              "detector labels the frame the robot delivered last")
        return capture.body_ids


class EvaluatedRobot:
    """The :class:`finder.robot.Robot` Protocol over the twin's TurtleBot2, recording truth in ``truth``."""

    def __init__(
        self, robot: TurtleBot2, truth: EpisodeTruth, frames: DeliveredFrames, perception_latency_s: float = 0.0
    ) -> None:
        self._robot = robot
        self._truth = truth
        self._frames = frames
        self._latency_s = perception_latency_s
        self._in_flight: deque[KinectCapture] = deque()  # captured, not yet delivered (oldest first)

    @property
    def control_period_s(self) -> float:
        return self._robot.control_period_s

    @property
    def limits(self) -> DriveLimits:
        return self._robot.limits

    @property
    def camera_intrinsics(self) -> CameraIntrinsics:
        return self._robot.camera_intrinsics

    def now_s(self) -> float:
        return self._robot.now_s()

    def odometry(self) -> OdometryReading:
        return self._robot.odometry()

    def capture(self) -> RgbdFrame:
        """A frame now, or with latency the newest frame taken at least that long ago."""
        self._in_flight.append(self._robot.capture_with_truth())
        due = self.now_s() - self._latency_s + 1e-9
        while len(self._in_flight) > 1 and self._in_flight[1].frame.stamp_s <= due:
            self._in_flight.popleft()
        self._frames.last_capture = self._in_flight[0]
        return self._in_flight[0].frame

    def command_velocity(self, command: VelocityCommand) -> None:
        self._robot.command_velocity(command)

    def tick(self) -> None:
        self._robot.tick()
        self._truth.true_path.append(self._robot.ground_truth_pose())


class SegmentationCamera(Protocol):
    """A camera that labels a frame from its per-pixel body ids (the semantic or the calibrated camera)."""

    def detect(self, frame: RgbdFrame, body_ids: NDArray[np.int32]) -> list[Detection]: ...


class GroundTruthDetector:
    """The Detector Protocol over a ground-truth camera: labels a delivered frame from its segmentation."""

    def __init__(self, frames: DeliveredFrames, camera: SegmentationCamera) -> None:
        self._frames = frames
        self._camera = camera

    def detect(self, frame: RgbdFrame) -> list[Detection]:
        return self._camera.detect(frame, self._frames.body_ids(frame))
