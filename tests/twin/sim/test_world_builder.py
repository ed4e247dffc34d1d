"""The PyBullet builder (DIRECT mode): bodies, id mapping, walls with doors, a rendered frame."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pybullet as pb
import pytest

from finder.geometry import look_at_camera_pose
from twin.sim.kinect import Kinect
from twin.sim.kinect_config import KinectConfig
from twin.sim.sim_config import SimConfig
from twin.sim.simulation import Simulation
from twin.sim.world_builder import BuilderConfig, spawn_world
from worlds.assets.cache import AssetCacheConfig, read_attribution
from worlds.assets.catalog import DEFAULT_FURNITURE_DIR, load_catalog
from worlds.assets.primitives import primitive_parts
from worlds.generator import generate_world
from worlds.model import Door, Wall, World
from worlds.walls import wall_pieces

pytestmark = pytest.mark.sim


def _primitive_config(tmp_path: Path) -> BuilderConfig:
    # An empty furniture folder: the path a machine without the Debian package takes.
    return BuilderConfig("auto", AssetCacheConfig(tmp_path / "cache", tmp_path / "no-furniture"))


def test_wall_pieces_leave_door_openings() -> None:
    wall = Wall("w", (0.0, 0.0), (4.0, 0.0), 0.1)
    door = Door("d", "w", 1.0, 0.0, 0.8, ("a", "b"), 2.05)
    expected = [(-0.05, 0.6, 0.0, 2.5), (0.6, 1.4, 2.05, 2.5), (1.4, 4.05, 0.0, 2.5)]
    assert np.allclose(wall_pieces(wall, [door]), expected)
    assert wall_pieces(wall, []) == [(-0.05, 4.05, 0.0, 2.5)]


def test_spawn_maps_bodies_to_instances_and_places_them(tmp_path: Path) -> None:
    world = generate_world(2)
    with Simulation(SimConfig(renderer="tiny")) as sim:
        spawned = spawn_world(world, sim.client_id, _primitive_config(tmp_path))
        assert spawned.real_asset_count == 0
        assert len(spawned.objects_by_body) == len(world.objects)
        assert len(spawned.floor_body_ids) == len(world.rooms) + 1  # a floor per room and the slab under the house
        assert set(spawned.objects_by_body.values()) == {(o.instance_id, o.category) for o in world.objects}
        for o in world.objects:  # every body at its pose
            position, orientation = pb.getBasePositionAndOrientation(spawned.body_by_instance[o.instance_id],
                                                                     physicsClientId=sim.client_id)
            assert np.allclose(position, (o.pose.x_m, o.pose.y_m, o.pose.z_m), atol=1e-6)
            assert math.remainder(pb.getEulerFromQuaternion(orientation)[2] - o.pose.yaw_rad, 2 * math.pi) == \
                pytest.approx(0.0, abs=1e-6)
        # ... and of its size: getAABB reports the base part only (maximal coordinates, the parts are
        # not links), so the check takes a one-part object, axis-aligned, on the floor.
        obj = next(o for o in world.objects if abs(math.remainder(o.pose.yaw_rad, math.pi / 2)) < 1e-6
                   and o.support_id is None and len(primitive_parts(o.category)) == 1)
        lo, hi = pb.getAABB(spawned.body_by_instance[obj.instance_id], -1, physicsClientId=sim.client_id)
        w, d, h = obj.size_m
        if abs(math.sin(obj.pose.yaw_rad)) > 0.5:
            w, d = d, w
        assert np.allclose(lo, [obj.pose.x_m - w / 2, obj.pose.y_m - d / 2, 0.0], atol=0.03)
        assert np.allclose(hi, [obj.pose.x_m + w / 2, obj.pose.y_m + d / 2, h], atol=0.03)


def test_a_primitive_collides_as_drawn_not_as_its_bounding_box(tmp_path: Path) -> None:
    # A plant: a pot (a cylinder 60% as wide as the box, 30% as tall) under a ball of foliage that
    # starts 0.24 of the height up. A ray 0.1 m up meets the pot; one by the box's corner meets nothing.
    world = generate_world(2)
    plant = next(o for o in world.objects if o.category == "plant")
    with Simulation(SimConfig(renderer="tiny")) as sim:
        spawned = spawn_world(replace(world, objects=(plant,)), sim.client_id, _primitive_config(tmp_path))
        body = spawned.body_by_instance[plant.instance_id]
        x, y, z = plant.pose.x_m, plant.pose.y_m, 0.1
        c, s = math.cos(plant.pose.yaw_rad), math.sin(plant.pose.yaw_rad)
        out = ((c - s) / math.sqrt(2.0), (s + c) / math.sqrt(2.0))  # along the box's diagonal, outwards
        corner_m = plant.size_m[0] / 2 * math.sqrt(2.0) - 0.03  # just inside the box's corner

        def hit(reach_m: float) -> bool:  # a 0.3 m ray inwards along the diagonal, ending reach_m from the axis
            end = (x + out[0] * reach_m, y + out[1] * reach_m, z)
            start = (end[0] + out[0] * 0.3, end[1] + out[1] * 0.3, z)
            return pb.rayTest(start, end, physicsClientId=sim.client_id)[0][0] == body

        assert hit(0.0)  # the pot
        assert not hit(corner_m)  # the bounding box's corner


def _living_room_only(world: World) -> World:
    room = next(r for r in world.rooms if r.room_type == "living room")
    return replace(world, objects=world.objects_in(room.room_id))


def _render_categories(world: World, config: BuilderConfig) -> tuple[set[str], float, int]:
    room = next(r for r in world.rooms if r.room_type == "living room")
    x0, y0, x1, y1 = room.bounds
    with Simulation(SimConfig(renderer="tiny")) as sim:
        spawned = spawn_world(world, sim.client_id, config)
        kinect = Kinect(sim, KinectConfig(width_px=160, height_px=120).noiseless(), np.random.default_rng(0))
        best: tuple[set[str], float] = (set(), 0.0)
        for eye in ([x0 + 0.3, y0 + 0.3], [x1 - 0.3, y1 - 0.3], [x0 + 0.3, y1 - 0.3], [x1 - 0.3, y0 + 0.3]):
            T = look_at_camera_pose(np.array([*eye, 1.2]), np.array([(x0 + x1) / 2, (y0 + y1) / 2, 0.4]))
            capture = kinect.capture(T, 0.0)
            seen = {spawned.objects_by_body[int(b)][1] for b in np.unique(capture.body_ids)
                    if int(b) in spawned.objects_by_body}
            if len(seen) > len(best[0]):
                best = (seen, float(capture.frame.rgb.std()))
        return best[0], best[1], spawned.real_asset_count


def test_rendered_furnished_room_shows_several_categories(tmp_path: Path) -> None:
    seen, rgb_std, n_real = _render_categories(generate_world(5), _primitive_config(tmp_path))
    assert n_real == 0
    assert rgb_std > 10.0  # not a blank image
    assert len(seen) >= 3 and {"sofa", "tv"} & seen


@pytest.mark.skipif(not DEFAULT_FURNITURE_DIR.is_dir(), reason="sweethome3d-furniture not installed")
def test_real_assets_render_and_are_credited(tmp_path: Path) -> None:
    catalog = load_catalog("sh3d")
    world = _living_room_only(generate_world(5, catalog=catalog))
    config = BuilderConfig("sh3d", AssetCacheConfig(tmp_path / "cache"))
    seen, rgb_std, n_real = _render_categories(world, config)
    assert n_real > 0 and rgb_std > 10.0 and len(seen) >= 3
    credits = read_attribution(tmp_path / "cache")
    assert credits and all(e["creator"] and e["license"] for e in credits.values())


@pytest.mark.skipif(not DEFAULT_FURNITURE_DIR.is_dir(), reason="sweethome3d-furniture not installed")
def test_a_real_model_collides_as_its_mesh_not_as_its_bounding_box(tmp_path: Path) -> None:
    # Horizontal rays through a chair's bounding box, every 5 cm across and up: its box stops them all,
    # its mesh only those that meet a leg, the seat or the back (the robot is stopped by what the Kinect sees).
    catalog = load_catalog("sh3d")
    world = generate_world(0, catalog=catalog)
    chair = next(o for o in world.objects if o.category == "chair" and o.asset_id.startswith("sh3d"))
    share = {}
    for collision in ("box", "mesh"):
        config = BuilderConfig("sh3d", AssetCacheConfig(tmp_path / "cache"), real_asset_collision=collision)
        with Simulation(SimConfig(renderer="tiny")) as sim:
            spawned = spawn_world(replace(world, objects=(chair,)), sim.client_id, config)
            body = spawned.body_by_instance[chair.instance_id]
            w, d, h = chair.size_m
            c, s = math.cos(chair.pose.yaw_rad), math.sin(chair.pose.yaw_rad)
            rays = [(u, z) for u in np.arange(-w / 2 + 0.025, w / 2, 0.05) for z in np.arange(0.025, h, 0.05)]
            starts, ends = [], []
            for u, z in rays:  # along the chair's depth axis, from a metre in front to a metre behind
                x, y = chair.pose.x_m + c * u, chair.pose.y_m + s * u
                starts.append((x + s * (d / 2 + 1.0), y - c * (d / 2 + 1.0), z))
                ends.append((x - s * (d / 2 + 1.0), y + c * (d / 2 + 1.0), z))
            hits = pb.rayTestBatch(starts, ends, physicsClientId=sim.client_id)
            share[collision] = sum(hit[0] == body for hit in hits) / len(rays)
    assert share["box"] == 1.0
    assert share["mesh"] < 0.8, share
