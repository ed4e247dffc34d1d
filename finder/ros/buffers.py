"""What the ROS robot keeps of its message streams: a short odometry history, a tf tree and
stamped message queues. Pure data structures (no locks, no network): the robot guards them.

Odometry at an image's stamp is interpolated between the two readings around it (position
linearly, heading along the shorter arc). The camera mount ``T_base_footprint_camera`` is the
composition of the tf chain between the two frames, through their nearest common ancestor, so a
tree rooted anywhere (``odom`` above the base, or a camera published relative to the base) works.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np

from finder.geometry import FloatArray, invert_transform, make_transform, rpy_to_matrix
from finder.types import Pose2D

MAX_TF_DEPTH = 64  # a longer chain is a cycle


@dataclass(frozen=True)
class OdometrySample:
    stamp_s: float
    pose: Pose2D
    linear_mps: float
    angular_radps: float


def interpolate_pose(a: Pose2D, b: Pose2D, fraction: float) -> Pose2D:
    """The pose ``fraction`` of the way from ``a`` to ``b`` (heading along the shorter arc)."""
    dyaw = math.remainder(b.yaw_rad - a.yaw_rad, 2.0 * math.pi)
    yaw = math.remainder(a.yaw_rad + fraction * dyaw, 2.0 * math.pi)
    return Pose2D(a.x_m + fraction * (b.x_m - a.x_m), a.y_m + fraction * (b.y_m - a.y_m), yaw)


class OdometryHistory:
    """The last ``capacity`` odometry readings, oldest first (stamps non-decreasing; an older reading
    than the newest, e.g. after a restarted driver, clears the history)."""

    def __init__(self, capacity: int) -> None:
        self._samples: deque[OdometrySample] = deque(maxlen=max(2, capacity))

    def add(self, sample: OdometrySample) -> None:
        if self._samples and sample.stamp_s < self._samples[-1].stamp_s:
            self._samples.clear()
        self._samples.append(sample)

    @property
    def latest(self) -> OdometrySample | None:
        return self._samples[-1] if self._samples else None

    def pose_at(self, stamp_s: float, tolerance_s: float) -> Pose2D | None:
        """The pose at ``stamp_s``: interpolated between the readings around it, or the nearest reading if it
        lies within ``tolerance_s``; None if the history does not reach that far (not yet, or no longer)."""
        samples = self._samples
        if not samples:
            return None
        if stamp_s >= samples[-1].stamp_s:
            return samples[-1].pose if stamp_s - samples[-1].stamp_s <= tolerance_s else None
        if stamp_s <= samples[0].stamp_s:
            return samples[0].pose if samples[0].stamp_s - stamp_s <= tolerance_s else None
        for before, after in zip(samples, list(samples)[1:], strict=False):
            if before.stamp_s <= stamp_s <= after.stamp_s:
                span = after.stamp_s - before.stamp_s
                fraction = 0.0 if span <= 0.0 else (stamp_s - before.stamp_s) / span
                return interpolate_pose(before.pose, after.pose, fraction)
        return None  # not reached: the stamps are ordered


class StampedQueue:
    """The last few messages of a topic with their stamps (kept raw: images are decoded on demand)."""

    def __init__(self, capacity: int) -> None:
        self._items: deque[tuple[float, Any]] = deque(maxlen=max(1, capacity))

    def add(self, stamp_s: float, message: Any) -> None:
        self._items.append((stamp_s, message))

    def __iter__(self) -> Iterator[tuple[float, Any]]:
        return iter(self._items)

    def __len__(self) -> int:
        return len(self._items)

    @property
    def latest(self) -> tuple[float, Any] | None:
        return self._items[-1] if self._items else None

    def nearest(self, stamp_s: float, tolerance_s: float) -> tuple[float, Any] | None:
        """The message stamped nearest ``stamp_s``, if within ``tolerance_s``."""
        best = min(self._items, key=lambda item: abs(item[0] - stamp_s), default=None)
        return best if best is not None and abs(best[0] - stamp_s) <= tolerance_s else None


class TransformTree:
    """The latest transform to each child frame from its parent (tf's tree: one parent per child)."""

    def __init__(self) -> None:
        self._parents: dict[str, tuple[str, FloatArray]] = {}

    def set(self, parent: str, child: str, T_parent_child: FloatArray) -> None:
        self._parents[child] = (parent, T_parent_child)

    def _to_root(self, frame: str) -> dict[str, FloatArray]:
        """Every ancestor of ``frame`` (itself included) -> ``T_ancestor_frame``."""
        chain = {frame: np.eye(4)}
        T, current = np.eye(4), frame
        while current in self._parents and len(chain) <= MAX_TF_DEPTH:
            parent, T_parent_current = self._parents[current]
            if parent in chain:
                break  # a cycle
            T = T_parent_current @ T
            chain[parent] = T
            current = parent
        return chain

    def lookup(self, target: str, source: str) -> FloatArray | None:
        """``T_target_source`` through the nearest common ancestor, or None if the frames are not connected."""
        from_source = self._to_root(source)
        T_target_ancestor, current = np.eye(4), target
        for _ in range(MAX_TF_DEPTH + 1):
            if current in from_source:
                return T_target_ancestor @ from_source[current]
            if current not in self._parents:
                return None
            parent, T_parent_current = self._parents[current]
            T_target_ancestor = T_target_ancestor @ invert_transform(T_parent_current)
            current = parent
        return None


def turtlebot2_camera_mount() -> FloatArray:
    """``T_base_footprint_camera_rgb_optical_frame`` of turtlebot_description's Kinect: base_link 0.0102 m above
    base_footprint, camera_rgb_frame at (-0.087, -0.0125, 0.287) m from base_link, optical rpy (-pi/2, 0, -pi/2)."""
    T_footprint_base = make_transform(np.eye(3), (0.0, 0.0, 0.0102))
    T_base_rgb = make_transform(np.eye(3), (-0.087, -0.0125, 0.287))
    T_rgb_optical = make_transform(rpy_to_matrix(-math.pi / 2.0, 0.0, -math.pi / 2.0), (0.0, 0.0, 0.0))
    return T_footprint_base @ T_base_rgb @ T_rgb_optical
