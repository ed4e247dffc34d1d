"""One decision step of any method's agent to a recording, as an episode in the twin and ``finder run`` on a
robot both write it. Imports neither the simulator nor the ``record`` extra (the recorder is handed in)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from finder.agent.navigation import PlannedNavigator

if TYPE_CHECKING:
    from finder.methods import AgentLike
    from finder.types import Pose2D, RgbdFrame
    from twin.recording.recorder import Recorder


def record_agent_step(
    recorder: Recorder, agent: AgentLike, frame: RgbdFrame | None, stamp_s: float, odom_pose: Pose2D,
    ground_truth_pose: Pose2D | None = None,
) -> None:
    """One decision step to a recording: the frame the agent last saw, its detections, maps, frontiers
    and planned path (nothing when it never looked: the oracle on the ground-truth grid)."""
    if frame is None:
        return
    nav = agent.navigator
    path_xy_m = nav.path_xy_m if isinstance(nav, PlannedNavigator) else None
    recorder.record_step(
        stamp_s, frame, odom_pose, detections=getattr(agent, "last_detections", ()), maps=agent.maps,
        frontiers=agent.frontiers, path_xy_m=path_xy_m, ground_truth_pose=ground_truth_pose,
    )
