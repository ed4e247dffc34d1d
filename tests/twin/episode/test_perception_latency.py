"""The rehearsal's perception latency: the agent receives the newest frame at least that old."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from finder.robot import Robot
from finder.types import CameraIntrinsics, Pose2D, RgbdFrame
from twin.episode.evaluated_robot import DeliveredFrames, EpisodeTruth, EvaluatedRobot
from twin.sim.kinect import KinectCapture


@dataclass
class ClockRobot:
    """Just enough of a TurtleBot2 for the evaluator wrapper: a clock, a pose and stamped captures."""

    time_s: float = 0.0
    control_period_s: float = 0.1

    def now_s(self) -> float:
        return self.time_s

    def tick(self) -> None:
        self.time_s = round(self.time_s + self.control_period_s, 9)

    def ground_truth_pose(self) -> Pose2D:
        return Pose2D(self.time_s, 0.0, 0.0)

    def capture_with_truth(self) -> KinectCapture:
        k = CameraIntrinsics.from_fov(4, 3, 1.0, 0.8)
        frame = RgbdFrame(self.time_s, np.zeros((3, 4, 3), np.uint8), np.zeros((3, 4), np.float32), k, np.eye(4),
                          0.8, 4.0)
        ids = np.full((3, 4), int(self.time_s * 10), dtype=np.int32)
        return KinectCapture(frame, ids, ids.copy(), np.eye(4))


def delivered_stamps(latency_s: float, decisions: int = 6, ticks: int = 4) -> list[float]:
    robot = ClockRobot()
    frames = DeliveredFrames()
    wrapper = EvaluatedRobot(robot, EpisodeTruth(robot), frames, latency_s)  # type: ignore[arg-type]
    stamps = []
    for _ in range(decisions):
        frame = wrapper.capture()
        assert int(frames.body_ids(frame)[0, 0]) == round(frame.stamp_s * 10)  # the truth of the frame delivered
        stamps.append(frame.stamp_s)
        for _ in range(ticks):
            wrapper.tick()
    return stamps


def test_no_latency_delivers_the_frame_just_taken() -> None:
    assert delivered_stamps(0.0) == [0.0, 0.4, 0.8, 1.2, 1.6, 2.0]


def test_400ms_latency_at_2_5_hz_delivers_the_previous_decisions_frame() -> None:
    # The first decision has nothing older; from then on the agent sees the frame of 0.4 s ago.
    assert delivered_stamps(0.4) == [0.0, 0.0, 0.4, 0.8, 1.2, 1.6]


def test_latency_between_decisions_rounds_to_the_newest_old_enough_frame() -> None:
    assert delivered_stamps(0.5) == [0.0, 0.0, 0.0, 0.4, 0.8, 1.2]


def test_the_evaluated_robot_exposes_the_robot_protocol_and_nothing_else() -> None:
    robot = ClockRobot()
    wrapper = EvaluatedRobot(robot, EpisodeTruth(robot), DeliveredFrames(), 0.0)  # type: ignore[arg-type]
    public = {name for name in dir(wrapper) if not name.startswith("_")}
    protocol = {name for name in dir(Robot) if not name.startswith("_")}
    assert public == protocol
    assert not hasattr(wrapper, "ground_truth_pose") and not hasattr(wrapper, "capture_with_truth")
