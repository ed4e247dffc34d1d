"""Reproducibility, shaping and the found judge of the Gymnasium env."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("gymnasium")

from finder.planning.geodesic import geodesic_distance_field_m
from finder.types import Pose2D
from tests.twin.gym.helpers import EPISODE, SHAPING_ONLY, expert_action, facing_case, small_env
from twin.config_files import override
from twin.episode.scene import build_scene
from twin.gym.goals import GoalDistances
from twin.gym.run import instances_in_view, visible_pixels

pytestmark = pytest.mark.sim


def _rollout(seed: int, actions: np.ndarray) -> list[tuple[object, ...]]:
    env = small_env()
    try:
        obs, info = env.reset(seed=seed)
        out: list[tuple[object, ...]] = [(obs["rgb"].copy(), obs["depth"].copy(), obs["odometry"].copy(), info)]
        for a in actions:
            obs, reward, terminated, truncated, info = env.step(a)
            out.append((obs["rgb"].copy(), obs["odometry"].copy(), reward, terminated, truncated, info))
        return out
    finally:
        env.close()


def _same(a: object, b: object) -> bool:
    if isinstance(a, np.ndarray):
        return isinstance(b, np.ndarray) and np.array_equal(a, b)
    if isinstance(a, tuple):
        return isinstance(b, tuple) and len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    return a == b


def test_same_seed_same_first_observation_and_trajectory() -> None:
    actions = np.random.default_rng(7).uniform([-0.2, -1.0], [0.5, 1.0], size=(8, 2)).astype(np.float32)
    first, second = _rollout(5, actions), _rollout(5, actions)
    assert all(_same(a, b) for a, b in zip(first, second, strict=True))
    other = _rollout(6, actions[:1])
    assert not _same(first[0], other[0])


def test_unseeded_resets_are_reproducible_from_the_config_seed() -> None:
    seeds = []
    for _ in range(2):
        env = small_env()
        try:
            seeds.append([env.reset()[1]["episode_seed"], env.reset()[1]["episode_seed"]])
        finally:
            env.close()
    assert seeds[0] == seeds[1] and seeds[0][0] != seeds[0][1]


def test_expert_driving_toward_a_target_earns_positive_shaping() -> None:
    env = small_env(reward=SHAPING_ONLY, budget_steps=40)
    try:
        _, info = env.reset(seed=5)
        d0 = info["goal_distance_m"]
        assert d0 > 3.0, "a seed whose start is ~4 m from every goal region"
        total, steps = 0.0, 0
        while info["goal_distance_m"] > 0.0 and steps < 40 and not info["found"]:
            _, reward, _, _, info = env.step(expert_action(env))
            total += float(reward)
            steps += 1
        assert total > 1.0
        if not info["found"]:  # shaping telescopes while no target is found
            assert total == pytest.approx(d0 - info["goal_distance_m"], abs=1e-9)
    finally:
        env.close()


def test_target_in_view_and_in_range_is_found_and_terminates() -> None:
    env = small_env(episode=facing_case(facing=True))
    try:
        _, info = env.reset(seed=0)
        assert info["remaining"] == info["targets"] and len(info["targets"]) == 1
        _, reward, terminated, truncated, info = env.step(np.zeros(2, np.float32))
        assert terminated and not truncated
        assert info["success"] and info["progress"] == 1.0 and info["found"] == info["targets"]
        assert float(reward) == pytest.approx(1.0 - 0.001, abs=0.05)  # +1 found, step cost, ~0 shaping
    finally:
        env.close()


def test_target_in_range_but_behind_the_robot_is_not_found() -> None:
    env = small_env(episode=facing_case(facing=False), budget_steps=2)
    try:
        env.reset(seed=0)
        _, _, terminated, _, info = env.step(np.zeros(2, np.float32))
        assert not terminated and info["found"] == () and info["progress"] == 0.0
    finally:
        env.close()


def test_found_judge_and_goal_distances_on_hand_made_cases() -> None:
    scene = build_scene(override(EPISODE, {"evaluation.compute_optimal": False}))
    target = scene.targets[0]
    index = scene.reachable[target][0]
    obj = scene.world.objects[index]
    c, s = math.cos(obj.pose.yaw_rad), math.sin(obj.pose.yaw_rad)
    reach = obj.size_m[0] / 2  # along the object's own x axis
    near = Pose2D(obj.pose.x_m + c * (reach + 0.5), obj.pose.y_m + s * (reach + 0.5), 0.0)
    far = Pose2D(obj.pose.x_m + c * (reach + 2.0), obj.pose.y_m + s * (reach + 2.0), 0.0)
    judge = scene.judge
    assert judge.is_found(target, near, {obj.instance_id}) and judge.is_found(target, near)
    assert not judge.is_found(target, near, set())  # in the env, only an instance in view counts
    assert not judge.is_found(target, far, {obj.instance_id})
    ids, by_body = np.array([[3, 3], [4, -1]], np.int32), {3: ("a", "x"), 4: ("a", "x")}
    assert visible_pixels(ids, by_body) == {"a": 3}
    assert instances_in_view(ids, by_body, 3) == {"a"} and instances_in_view(ids, by_body, 4) == set()

    goals = GoalDistances.build(scene.world, scene.costmap, scene.targets, scene.reachable, 1.0)
    spec = scene.costmap.spec
    rc = tuple(int(v) for v in spec.world_to_cell(scene.start.x_m, scene.start.y_m))
    from_start = geodesic_distance_field_m(scene.costmap, rc)  # type: ignore[arg-type]
    x, y = spec.cell_to_world(*rc)
    for t in scene.targets:
        region = np.isfinite(goals.fields[t]) & (goals.fields[t] == 0.0)
        assert region.any()
        assert goals.distance_m(float(x), float(y), [t]) == pytest.approx(float(from_start[region].min()))
    assert goals.distance_m(float(x), float(y), []) == 0.0
