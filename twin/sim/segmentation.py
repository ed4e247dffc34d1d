"""Detections from a frame's segmentation: its visible instances, walked once for every ground-truth camera.

A capture's per-pixel body ids and a body id -> (instance, category) map give each visible instance its
mask. :func:`detect_instances` walks them in order of first body id and asks the camera's error model
(:class:`InstanceErrors`) what the detector reports for each, then adds the model's false positives. The
semantic camera (``twin.sim.semantic_camera``) and the calibrated camera (``twin.sim.calibrated_camera``)
differ only in that error model.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from finder.errors import ConfigError
from finder.types import Detection, RgbdFrame

InstanceKey = int | str  # any instance name; the world builder uses its string instance ids


class SegmentedCapture(Protocol):
    """What a camera needs of a Kinect capture (``twin.sim.kinect.KinectCapture`` fits)."""

    @property
    def frame(self) -> RgbdFrame: ...

    @property
    def body_ids(self) -> NDArray[np.int32]: ...


class InstanceErrors(Protocol):
    """A camera's error model: what it reports for one visible instance, and the false positives of a frame."""

    def report(
        self, frame: RgbdFrame, instance: InstanceKey, category: str, mask: NDArray[np.bool_]
    ) -> Detection | None:
        """The detection reported for a visible instance (its non-empty mask), None when it is missed."""
        ...

    def false_positives(self, shape: tuple[int, ...]) -> list[Detection]:
        """The detections on background of a frame of ``shape`` (rows, columns)."""
        ...


def instance_masks(
    body_ids: NDArray[np.int32], body_to_object: Mapping[int, tuple[InstanceKey, str]]
) -> dict[InstanceKey, tuple[str, NDArray[np.bool_]]]:
    """instance -> (category, visible mask), in order of first body id; bodies of one instance merged."""
    out: dict[InstanceKey, tuple[str, NDArray[np.bool_]]] = {}
    hit = body_ids[body_ids >= 0]
    for body in np.flatnonzero(np.bincount(hit.ravel())) if hit.size else ():  # the ids seen, ascending
        if int(body) not in body_to_object:
            continue
        instance, category = body_to_object[int(body)]
        mask = body_ids == body
        if instance in out:
            out[instance] = (category, out[instance][1] | mask)
        else:
            out[instance] = (category, mask)
    return out


def detect_instances(
    frame: RgbdFrame,
    body_ids: NDArray[np.int32],
    body_to_object: Mapping[int, tuple[InstanceKey, str]],
    errors: InstanceErrors,
) -> list[Detection]:
    """Detections of one frame: the reported instances in order of first body id, then the false positives."""
    if body_ids.shape != frame.depth_m.shape:
        raise ConfigError(f"body_ids shape {body_ids.shape} != depth shape {frame.depth_m.shape}")
    found: list[Detection] = []
    for instance, (category, mask) in instance_masks(body_ids, body_to_object).items():
        det = errors.report(frame, instance, category, mask)
        if det is not None:
            found.append(det)
    found.extend(errors.false_positives(body_ids.shape))
    return found


class SegmentationCamera:
    """A ground-truth camera: the detections :func:`detect_instances` gives under ``errors``, its error model.
    The semantic and the calibrated cameras are this camera with their own error model."""

    def __init__(self, body_to_object: Mapping[int, tuple[InstanceKey, str]], errors: InstanceErrors) -> None:
        self._body_to_object = dict(body_to_object)
        self._errors = errors

    def detect_capture(self, capture: SegmentedCapture) -> list[Detection]:
        return self.detect(capture.frame, capture.body_ids)

    def detect(self, frame: RgbdFrame, body_ids: NDArray[np.int32]) -> list[Detection]:
        """Detections of one frame: reported instances in body-id order, then the false positives."""
        return detect_instances(frame, body_ids, self._body_to_object, self._errors)
