"""FinderMaps: the maps of one episode (M_o, M_s, StO, OtO), their fusion and frontiers.

``update`` is the per-frame work (local to the window the camera can see); ``unified`` and
``frontiers`` are evaluated on demand at decision time, over the explored bounding box only.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from finder.errors import ConfigError
from finder.mapping.cooccurrence import CooccurrenceMatrix, OtoConfig, neighbourhood_oto, oto_scores
from finder.mapping.frontiers import Frontier, FrontierConfig, find_frontiers
from finder.mapping.fusion import FusionConfig, fuse
from finder.mapping.grid import GridSpec, OccupancyGrid
from finder.mapping.occupancy import OccupancyConfig, OccupancyMap
from finder.mapping.projection import DepthProjector
from finder.mapping.scene_map import SceneToObjectConfig, SceneToObjectMap, ScoreError
from finder.mapping.semantic import SemanticConfig, SemanticMap
from finder.mapping.value_cone import column_depth_cone
from finder.mapping.visibility import Visibility, VisibilityConfig, Window, compute_visibility
from finder.perception.embedding import TextEmbedder
from finder.types import Detection, Pose2D, RgbdFrame

FloatArray32 = NDArray[np.float32]
Scores = Mapping[str, float] | Sequence[float] | NDArray[np.floating]


@dataclass(frozen=True)
class FinderMapsConfig:
    pixel_stride: int = 2  # use every 2nd row and column of the depth image
    occupancy: OccupancyConfig = field(default_factory=OccupancyConfig)
    visibility: VisibilityConfig = field(default_factory=VisibilityConfig)
    semantic: SemanticConfig = field(default_factory=SemanticConfig)
    scene_to_object: SceneToObjectConfig = field(default_factory=SceneToObjectConfig)
    fusion: FusionConfig = field(default_factory=FusionConfig)
    oto: OtoConfig = field(default_factory=OtoConfig)
    frontier: FrontierConfig = field(default_factory=FrontierConfig)

    def __post_init__(self) -> None:
        if self.pixel_stride < 1:
            raise ConfigError(f"FinderMapsConfig.pixel_stride must be >= 1, got {self.pixel_stride}")


class FinderMaps:
    """Owns every map of one episode; targets are the leading axis of the StO/OtO channels."""

    def __init__(
        self,
        spec: GridSpec,
        embedder: TextEmbedder,
        targets: Sequence[str] = (),
        config: FinderMapsConfig | None = None,
    ) -> None:
        self.spec = spec
        self.config = config or FinderMapsConfig()
        self.occupancy = OccupancyMap(spec, self.config.occupancy)
        self.semantic = SemanticMap(spec, self.config.semantic)
        self.scene = SceneToObjectMap(spec, (), self.config.scene_to_object)
        self.cooccurrence = CooccurrenceMatrix(embedder)
        self._projector = DepthProjector(self.config.pixel_stride)
        self._priorities: dict[str, float] = {}
        self.set_targets(targets)

    @property
    def targets(self) -> tuple[str, ...]:
        return self.scene.targets

    def set_targets(self, targets: Sequence[str], priorities: Mapping[str, float] | None = None) -> None:
        """Change the search list; retained targets keep their maps. Priorities default to 1."""
        prio = dict(priorities or {})
        for name, w in prio.items():
            if not (w >= 0.0 and np.isfinite(w)):
                raise ScoreError(f"priority of {name!r} must be finite and >= 0, got {w}")
        self.scene.set_targets(targets)
        self._priorities = {t: float(prio.get(t, self._priorities.get(t, 1.0))) for t in self.targets}

    def unified_max(self) -> float:
        """The most a cell of the unified map can hold: every fused channel at 1, times its target's weight."""
        channels = int(self.config.fusion.use_scene_to_object) + int(self.config.fusion.use_object_to_object)
        return channels * sum(self._priorities.values())

    def drop_target(self, name: str) -> None:
        """A found target leaves every channel (paper: O_tgt <- O_tgt minus {o})."""
        self.scene.drop_target(name)
        self._priorities.pop(name, None)

    def update(
        self,
        frame: RgbdFrame,
        detections: Sequence[Detection],
        scene_scores: Scores,
        targets: Sequence[str] | None = None,
        footprint: Pose2D | None = None,
    ) -> Visibility:
        """Integrate one frame into M_o, M_s and StO; returns what the camera saw. ``footprint``:
        the robot's (odometry) pose at the frame, whose disc is marked seen and free in M_o."""
        if targets is not None and tuple(targets) != self.targets:
            self.set_targets(targets)
        scores = self.scene.score_vector(scene_scores)
        proj = self._projector.project(frame)
        obstacle, hits = self.occupancy.obstacle_hits(proj)
        band_top = self.occupancy.config.obstacle_max_z_m
        vis = compute_visibility(self.spec, proj, obstacle, hits, self.config.visibility, band_top)
        self.occupancy.integrate(vis)
        if footprint is not None:
            self.occupancy.clear_footprint(footprint)
        self.semantic.update(proj, detections, vis)
        if self.config.scene_to_object.cone == "column_depth":
            self.scene.update(*column_depth_cone(self.spec, proj, self.config.visibility.n_bearing_bins), scores)
        else:
            self.scene.update(vis.flat_index, vis.cone, scores)
        return vis

    def occupancy_grid(self) -> OccupancyGrid:
        return self.occupancy.grid()

    def cooccurrence_matrix(self) -> FloatArray32:
        """W (L x K) for the current vocabulary and targets."""
        return self.cooccurrence.matrix(self.semantic.labels, self.targets)

    def oto(self, window: Window | None = None) -> FloatArray32:
        """V_OtO (K x H x W, or over ``window``), Eq. 5 (or its neighbourhood read-out, ``config.oto``)."""
        win = window or Window(0, 0, *self.spec.shape)
        sl = _slices(win)
        evidence = self.semantic.evidence[:, sl[0], sl[1]]
        if self.config.oto.readout == "neighbourhood":
            return neighbourhood_oto(evidence, self.cooccurrence_matrix(), self.spec.resolution_m, self.config.oto)
        return oto_scores(evidence, self.cooccurrence_matrix())

    def unified(self) -> FloatArray32:
        """The unified score map H x W (Eq. 6), zero-information cells included."""
        out = np.zeros(self.spec.shape, dtype=np.float32)
        win = self.occupancy.explored_window()
        if win is None or not self.targets:
            return out
        rs, cs = _slices(win)
        weights = np.array([self._priorities[t] for t in self.targets], dtype=np.float32)
        partial = win.rows * win.cols < self.spec.height_cells * self.spec.width_cells
        inside, outside = fuse(
            self.scene.values[:, rs, cs], self.oto(win), weights, self.config.fusion, outside_is_zero=partial
        )
        out[:] = outside
        out[rs, cs] = inside
        return out

    def frontiers(self, robot_pose: Pose2D) -> list[Frontier]:
        """Frontiers sorted by value, each with its distance from ``robot_pose``. The value reads the
        unified map, or with ``frontier.value_map="scene"`` the raw StO value map (VLFM's read-out of
        its own map; with several targets, their cell-wise maximum)."""
        occ = self.occupancy
        win = occ.explored_window()
        if win is None:
            return []
        return find_frontiers(
            self.spec, occ.free(), occ.unknown(), self.frontier_value_map(), robot_pose, self.config.frontier, win
        )

    def frontier_value_map(self) -> FloatArray32:
        """The map the frontier read-out reads (see :meth:`frontiers`)."""
        if self.config.frontier.value_map == "unified":
            return self.unified()
        if not self.targets:
            return np.zeros(self.spec.shape, dtype=np.float32)
        return self.scene.values.max(axis=0)


def _slices(win: Window) -> tuple[slice, slice]:
    return slice(win.row0, win.row0 + win.rows), slice(win.col0, win.col0 + win.cols)
