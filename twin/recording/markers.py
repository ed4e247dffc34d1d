"""Foxglove scene and image markers: the planned path, frontiers with their values, detection boxes.

Each ``SceneUpdate`` replaces one entity by id, so a new message redraws the previous one; an
empty list of frontiers or path points sends the entity without primitives, which clears it.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from foxglove_schemas_protobuf.ImageAnnotations_pb2 import ImageAnnotations
from foxglove_schemas_protobuf.LinePrimitive_pb2 import LinePrimitive
from foxglove_schemas_protobuf.Point2_pb2 import Point2
from foxglove_schemas_protobuf.Point3_pb2 import Point3
from foxglove_schemas_protobuf.PointsAnnotation_pb2 import PointsAnnotation
from foxglove_schemas_protobuf.SceneEntity_pb2 import SceneEntity
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from foxglove_schemas_protobuf.SpherePrimitive_pb2 import SpherePrimitive
from foxglove_schemas_protobuf.TextAnnotation_pb2 import TextAnnotation
from foxglove_schemas_protobuf.TextPrimitive_pb2 import TextPrimitive
from foxglove_schemas_protobuf.Vector3_pb2 import Vector3
from numpy.typing import ArrayLike

from finder.mapping.frontiers import Frontier
from finder.types import Detection, Pose2D
from twin.recording.foxglove_messages import color, pose_from_pose2d, timestamp

PATH_ENTITY = "plan_path"
FRONTIER_ENTITY = "frontiers"


def path_update(t_ns: int, frame_id: str, path_xy_m: ArrayLike, z_m: float = 0.05) -> SceneUpdate:
    """An (N, 2) path in metres -> one line strip slightly above the floor."""
    xy = np.asarray(path_xy_m, dtype=np.float64).reshape(-1, 2)
    lines = []
    if len(xy) >= 2:
        points = [Point3(x=float(x), y=float(y), z=z_m) for x, y in xy]
        lines.append(
            LinePrimitive(
                type=LinePrimitive.LINE_STRIP,
                pose=pose_from_pose2d(Pose2D(0.0, 0.0, 0.0)),
                thickness=0.04,
                scale_invariant=False,
                points=points,
                color=color(0.1, 0.6, 1.0),
            )
        )
    entity = SceneEntity(timestamp=timestamp(t_ns), frame_id=frame_id, id=PATH_ENTITY, lines=lines)
    return SceneUpdate(entities=[entity])


def frontier_update(
    t_ns: int, frame_id: str, frontiers: Sequence[Frontier], chosen: int | None = None, diameter_m: float = 0.2
) -> SceneUpdate:
    """Frontier midpoints as spheres (the ``chosen`` index in green), each labelled with its value."""
    spheres: list[SpherePrimitive] = []
    texts: list[TextPrimitive] = []
    for i, f in enumerate(frontiers):
        rgb = (0.1, 0.9, 0.2) if i == chosen else (1.0, 0.55, 0.0)
        spheres.append(
            SpherePrimitive(
                pose=pose_from_pose2d(Pose2D(f.x_m, f.y_m, 0.0), z_m=diameter_m / 2.0),
                size=Vector3(x=diameter_m, y=diameter_m, z=diameter_m),
                color=color(*rgb, a=0.9),
            )
        )
        texts.append(
            TextPrimitive(
                pose=pose_from_pose2d(Pose2D(f.x_m, f.y_m, 0.0), z_m=diameter_m + 0.1),
                billboard=True,
                font_size=14.0,
                scale_invariant=True,
                color=color(1.0, 1.0, 1.0),
                text=f"{f.value:.3f}",
            )
        )
    entity = SceneEntity(timestamp=timestamp(t_ns), frame_id=frame_id, id=FRONTIER_ENTITY, spheres=spheres, texts=texts)
    return SceneUpdate(entities=[entity])


def detection_annotations(t_ns: int, detections: Sequence[Detection]) -> ImageAnnotations:
    """Boxes (closed line loops) and ``label score`` texts in image pixel coordinates."""
    boxes: list[PointsAnnotation] = []
    texts: list[TextAnnotation] = []
    for det in detections:
        u0, v0, u1, v1 = (float(v) for v in det.box_xyxy_px)
        corners = [Point2(x=u0, y=v0), Point2(x=u1, y=v0), Point2(x=u1, y=v1), Point2(x=u0, y=v1)]
        boxes.append(
            PointsAnnotation(
                timestamp=timestamp(t_ns),
                type=PointsAnnotation.LINE_LOOP,
                points=corners,
                outline_color=color(0.0, 1.0, 0.3),
                thickness=2.0,
            )
        )
        texts.append(
            TextAnnotation(
                timestamp=timestamp(t_ns),
                position=Point2(x=u0, y=max(0.0, v0 - 2.0)),
                text=f"{det.label} {det.score:.2f}",
                font_size=12.0,
                text_color=color(0.0, 0.0, 0.0),
                background_color=color(0.0, 1.0, 0.3, 0.8),
            )
        )
    return ImageAnnotations(points=boxes, texts=texts)
