"""Spawn a ``World`` into a PyBullet client: floors, walls with door openings, static objects.

Each object is one static multi-body with one link per part of one colour and texture (PyBullet
draws a mesh in one colour and one texture). A primitive part collides as its own box, cylinder or
sphere; a real asset as its bounding box. Shapes are created once per asset and size and shared by
its instances. Real Sweet Home 3D assets come from the asset cache; any object whose asset is a
primitive, unknown or unavailable gets the primitive of its category scaled to the object's size.

A textured part's OBJ names its own MTL and image, and PyBullet loads the image with the visual
shape, for TinyRenderer and the EGL plugin alike; its ``rgbaColor`` multiplies the texture. A
texture cannot be set afterwards with ``changeVisualShape(textureUniqueId=...)``: in maximal
coordinates every shape of a body sits on link -1, where the texture goes to all of them (the EGL
plugin ignores ``shapeIndex``; TinyRenderer textures all of them for index 0, none for any other),
and on links 0.. the call changes nothing.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import pybullet as pb

from worlds.assets.cache import AssetCache, AssetCacheConfig
from worlds.assets.catalog import AssetCatalog, load_catalog
from worlds.assets.convert import AssetConversionError
from worlds.assets.primitives import primitive_parts
from worlds.assets.spec import AssetSpec
from worlds.geometry2d import rectilinear_rectangles
from worlds.model import PlacedObject, Room, World
from worlds.walls import WallBox, wall_boxes

Rgba = tuple[float, float, float, float]
FLOOR_THICKNESS_M = 0.05
BASE_FLOOR_RGBA: Rgba = (0.5, 0.5, 0.5, 1.0)
FLOOR_RGBA: dict[str, Rgba] = {
    "living room": (0.62, 0.47, 0.33, 1.0), "lounge": (0.58, 0.44, 0.32, 1.0), "study": (0.55, 0.45, 0.35, 1.0),
    "bedroom": (0.70, 0.60, 0.48, 1.0), "dining room": (0.60, 0.50, 0.38, 1.0),
    "kitchen": (0.80, 0.80, 0.78, 1.0), "bathroom": (0.85, 0.88, 0.90, 1.0), "hallway": (0.55, 0.52, 0.50, 1.0),
}


@dataclass(frozen=True)
class BuilderConfig:
    """``asset_source``: ``auto`` uses real models when the Debian package is installed.
    ``real_asset_collision``: a real model collides as its bounding box, or as its own (decimated)
    meshes, static triangle meshes that match what the Kinect sees."""

    asset_source: Literal["auto", "primitive", "sh3d"] = "auto"
    cache: AssetCacheConfig = field(default_factory=AssetCacheConfig)
    wall_rgba: Rgba = (0.93, 0.91, 0.86, 1.0)
    exterior_wall_rgba: Rgba = (0.85, 0.83, 0.80, 1.0)
    real_asset_collision: Literal["box", "mesh"] = "mesh"


@dataclass(frozen=True)
class SpawnedWorld:
    """What the builder created. ``objects_by_body`` maps body id -> (instance id, category);
    ``floor_body_ids`` holds the base slab, then one floor per room in ``world.rooms`` order;
    ``wall_boxes`` the box each of ``wall_body_ids`` draws."""

    world: World
    objects_by_body: dict[int, tuple[str, str]]
    body_by_instance: dict[str, int]
    floor_body_ids: tuple[int, ...]
    wall_body_ids: tuple[int, ...]
    real_asset_count: int
    wall_boxes: tuple[WallBox, ...] = ()


_Visual = list[int]  # visual shape ids, each with its offset in the object frame
_Collision = list[int]  # collision shape ids, one per visual part


def static_parts_body(
    client_id: int,
    visuals: Sequence[int],
    position: tuple[float, float, float],
    yaw_rad: float = 0.0,
    collision: int | Sequence[int] = -1,
) -> int:
    """A static multi-body drawn by several visual shapes (PyBullet draws a mesh in one colour): the
    first on the base, one fixed link per other part. ``collision``: a shape id (or -1) for the
    base, or one per part, in the order of ``visuals``.

    Maximal coordinates: the parts become plain static rigid bodies, which a physics step leaves
    alone; in reduced coordinates every step ran forward kinematics over each piece of furniture's
    links (about half of a step's cost with the robot in a furnished house). The price: camera
    segmentation reports the body, not the part (link -1)."""
    n = len(visuals) - 1
    collisions = [collision] + [-1] * n if isinstance(collision, int) else list(collision)
    if len(collisions) != n + 1:
        raise ValueError(f"{len(collisions)} collision shapes for {n + 1} parts")
    return int(pb.createMultiBody(
        baseMass=0.0, baseCollisionShapeIndex=collisions[0], baseVisualShapeIndex=visuals[0], basePosition=position,
        baseOrientation=pb.getQuaternionFromEuler((0.0, 0.0, yaw_rad)), linkMasses=[0.0] * n,
        linkCollisionShapeIndices=collisions[1:], linkVisualShapeIndices=list(visuals[1:]),
        linkPositions=[(0.0, 0.0, 0.0)] * n, linkOrientations=[(0.0, 0.0, 0.0, 1.0)] * n,
        linkInertialFramePositions=[(0.0, 0.0, 0.0)] * n, linkInertialFrameOrientations=[(0.0, 0.0, 0.0, 1.0)] * n,
        linkParentIndices=[0] * n, linkJointTypes=[pb.JOINT_FIXED] * n, linkJointAxis=[(0.0, 0.0, 1.0)] * n,
        useMaximalCoordinates=True, physicsClientId=client_id,
    ))


class _Spawner:
    def __init__(self, client_id: int, catalog: AssetCatalog, cache: AssetCache | None, mesh_collision: bool = False
                 ) -> None:
        self.cid = client_id
        self.catalog = catalog
        self.cache = cache
        self.mesh_collision = mesh_collision
        self._shapes: dict[tuple[str, tuple[float, float, float]], tuple[_Visual, _Collision | None]] = {}

    def _box_visual(self, half: tuple[float, float, float], rgba: Rgba,
                    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> int:
        return int(pb.createVisualShape(pb.GEOM_BOX, halfExtents=half, rgbaColor=rgba, visualFramePosition=offset,
                                        physicsClientId=self.cid))

    def static_box(self, center: tuple[float, float, float], half: tuple[float, float, float], yaw: float,
                   rgba: Rgba) -> int:
        col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=self.cid)
        quat = pb.getQuaternionFromEuler((0.0, 0.0, yaw))
        return int(pb.createMultiBody(0.0, col, self._box_visual(half, rgba), center, quat, useMaximalCoordinates=True,
                                      physicsClientId=self.cid))

    def _primitive_parts(self, category: str, size: tuple[float, float, float]) -> tuple[_Visual, _Collision]:
        """Visual and collision shapes of the same primitives: the robot bumps into what the Kinect
        sees (a plant's bounding box stuck out as invisible corners beyond its pot and foliage)."""
        visuals: _Visual = []
        collisions: _Collision = []
        w, d, h = size
        for part in primitive_parts(category):
            (fx, fy, fz), (sx, sy, sz) = part.center_frac, part.extent_frac
            at = {"physicsClientId": self.cid}
            pos = ((fx - 0.5) * w, (fy - 0.5) * d, fz * h)
            if part.shape == "box":
                half = (sx * w / 2, sy * d / 2, sz * h / 2)
                vis = self._box_visual(half, part.rgba, pos)
                col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, collisionFramePosition=pos, **at)
            elif part.shape == "cylinder":
                r, length = min(sx * w, sy * d) / 2, sz * h
                vis = pb.createVisualShape(pb.GEOM_CYLINDER, radius=r, length=length, rgbaColor=part.rgba,
                                           visualFramePosition=pos, **at)
                col = pb.createCollisionShape(pb.GEOM_CYLINDER, radius=r, height=length, collisionFramePosition=pos,
                                              **at)
            else:
                r = min(sx * w, sy * d, sz * h) / 2
                vis = pb.createVisualShape(pb.GEOM_SPHERE, radius=r, rgbaColor=part.rgba, visualFramePosition=pos, **at)
                col = pb.createCollisionShape(pb.GEOM_SPHERE, radius=r, collisionFramePosition=pos, **at)
            visuals.append(int(vis))
            collisions.append(int(col))
        return visuals, collisions

    def _real_parts(self, spec: AssetSpec, size: tuple[float, float, float]
                    ) -> tuple[_Visual, _Collision | None] | None:
        """One mesh shape per part of the converted asset (a textured part brings its texture, its MTL) and,
        with mesh collision, one static triangle mesh per part; None where the asset cannot be converted."""
        if self.cache is None:
            return None
        try:
            asset = self.cache.get(spec)
        except AssetConversionError:
            return None
        scale = [s / a for s, a in zip(size, asset.size_m, strict=True)]
        visuals = [int(pb.createVisualShape(pb.GEOM_MESH, fileName=str(p.mesh_path), meshScale=scale,
                                            rgbaColor=p.rgba, physicsClientId=self.cid))
                   for p in asset.parts]
        if not self.mesh_collision:
            return visuals, None
        collisions = [int(pb.createCollisionShape(pb.GEOM_MESH, fileName=str(p.mesh_path), meshScale=scale,
                                                  flags=pb.GEOM_FORCE_CONCAVE_TRIMESH, physicsClientId=self.cid))
                      for p in asset.parts]
        return visuals, collisions

    def shapes(self, obj: PlacedObject) -> tuple[_Visual, _Collision | None]:
        """Visual shapes per part and, for primitives (and real assets with mesh collision), matching
        collision shapes (None for a real asset colliding as its bounding box). Created once per asset and size."""
        key = (obj.asset_id, obj.size_m)
        if key not in self._shapes:
            spec = self.catalog.by_id(obj.asset_id)
            real = self._real_parts(spec, obj.size_m) if spec and spec.source == "sh3d" else None
            self._shapes[key] = real or self._primitive_parts(obj.category, obj.size_m)
        return self._shapes[key]

    def spawn_object(self, obj: PlacedObject) -> tuple[int, bool]:
        """The object's body, and whether it is a real asset."""
        visual, collision = self.shapes(obj)
        spec = self.catalog.by_id(obj.asset_id)
        real = collision is None or (spec is not None and spec.source == "sh3d" and self.mesh_collision)
        if collision is None:
            w, d, h = obj.size_m
            collision = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=(w / 2, d / 2, h / 2),
                                                collisionFramePosition=(0.0, 0.0, h / 2), physicsClientId=self.cid)
        position = (obj.pose.x_m, obj.pose.y_m, obj.pose.z_m)
        return static_parts_body(self.cid, visual, position, obj.pose.yaw_rad, collision), real


def _spawn_walls(sp: _Spawner, world: World, cfg: BuilderConfig) -> list[tuple[int, WallBox]]:
    walls = []
    for wall in world.walls:
        rgba = cfg.exterior_wall_rgba if wall.exterior else cfg.wall_rgba
        for box in wall_boxes(wall, [d for d in world.doors if d.wall_id == wall.wall_id]):
            center = (box.center_x_m, box.center_y_m, (box.z0_m + box.z1_m) / 2)
            half = (box.length_m / 2, box.thickness_m / 2, (box.z1_m - box.z0_m) / 2)
            walls.append((sp.static_box(center, half, box.yaw_rad, rgba), box))
    return walls


def _spawn_base_floor(sp: _Spawner, world: World, margin_m: float = 1.0) -> int:
    """The one collision floor: a slab under the whole house, top at z = 0. Room floors stop at their
    walls, so colliding with them made each door opening a gap that a wheel dropped into (the robot
    then rested on its casters with unloaded wheels). Only the door openings are drawn (grey, 2 mm
    low): a slab drawn under the room floors cost the renderer a screenful of hidden pixels."""
    x0, y0, x1, y1 = world.bounds
    centre = ((x0 + x1) / 2, (y0 + y1) / 2, -FLOOR_THICKNESS_M / 2)
    half = ((x1 - x0) / 2 + margin_m, (y1 - y0) / 2 + margin_m, FLOOR_THICKNESS_M / 2)
    col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=sp.cid)
    walls = {w.wall_id: w for w in world.walls}
    thresholds = []
    for door in world.doors:
        wall = walls[door.wall_id]
        gap = (door.width_m / 2, wall.thickness_m / 2, FLOOR_THICKNESS_M / 2)
        offset = (door.center_x_m - centre[0], door.center_y_m - centre[1], -0.002)
        along = pb.getQuaternionFromEuler((0.0, 0.0, wall.yaw_rad))
        thresholds.append(int(pb.createVisualShape(
            pb.GEOM_BOX, halfExtents=gap, rgbaColor=BASE_FLOOR_RGBA, visualFramePosition=offset,
            visualFrameOrientation=along, physicsClientId=sp.cid)))
    return static_parts_body(sp.cid, thresholds or [-1], centre, 0.0, col)


def _spawn_floor(sp: _Spawner, room: Room) -> int:
    """One static, visual-only body per room: a box per rectangle of its (rectilinear) polygon.

    The robot collides with the base slab alone: coplanar room boxes would put internal edges at
    every room boundary, where Bullet's contacts kick a rolling wheel. Boxes, not an inline mesh:
    the EGL renderer plugin cannot draw vertex-array meshes.
    """
    rgba = FLOOR_RGBA.get(room.room_type, (0.6, 0.6, 0.6, 1.0))
    rects = rectilinear_rectangles(room.polygon)
    ox, oy = (rects[0][0] + rects[0][2]) / 2, (rects[0][1] + rects[0][3]) / 2
    visuals = []
    for x0, y0, x1, y1 in rects:
        half = ((x1 - x0) / 2, (y1 - y0) / 2, FLOOR_THICKNESS_M / 2)
        visuals.append(sp._box_visual(half, rgba, ((x0 + x1) / 2 - ox, (y0 + y1) / 2 - oy, 0.0)))
    return static_parts_body(sp.cid, visuals, (ox, oy, -FLOOR_THICKNESS_M / 2))


def spawn_world(world: World, client_id: int, config: BuilderConfig | None = None,
                catalog: AssetCatalog | None = None) -> SpawnedWorld:
    """Create every body of ``world`` in ``client_id`` (all static) and return the id mapping."""
    cfg = config or BuilderConfig()
    cat = catalog or load_catalog(cfg.asset_source, cfg.cache.furniture_dir)
    cache = AssetCache(cfg.cache) if cat.has_real_assets else None
    sp = _Spawner(client_id, cat, cache, cfg.real_asset_collision == "mesh")
    pb.configureDebugVisualizer(pb.COV_ENABLE_RENDERING, 0, physicsClientId=client_id)
    try:
        # Creation order is TinyRenderer's drawing order, and it shades every fragment that passes the
        # depth test, so occluders go first: walls, then furniture, then the floors they hide, the base
        # slab (under the room floors) last. About a third less rendering than floors-first.
        walls = _spawn_walls(sp, world, cfg)
        by_body: dict[int, tuple[str, str]] = {}
        by_instance: dict[str, int] = {}
        n_real = 0
        for obj in world.objects:
            body, real = sp.spawn_object(obj)
            by_body[body] = (obj.instance_id, obj.category)
            by_instance[obj.instance_id] = body
            n_real += int(real)
        room_floors = [_spawn_floor(sp, room) for room in world.rooms]
        floors = [_spawn_base_floor(sp, world), *room_floors]
    finally:
        pb.configureDebugVisualizer(pb.COV_ENABLE_RENDERING, 1, physicsClientId=client_id)
    return SpawnedWorld(world, by_body, by_instance, tuple(floors), tuple(b for b, _ in walls), n_real,
                        tuple(box for _, box in walls))
