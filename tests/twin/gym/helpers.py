"""Small, fast configurations of the Gymnasium env and a scripted expert for its tests."""

from __future__ import annotations

import math

import numpy as np

from finder.types import Pose2D
from tests.small_house import small_episode
from twin.config_files import override
from twin.episode.config import EpisodeConfig
from twin.episode.scene import EpisodeScene, build_scene
from twin.evaluation.found import footprint_distance_m
from twin.gym.env import FinderSearchEnv, FinderSearchEnvConfig, RewardWeights

EPISODE = small_episode({"world.seed": 1, "task.seed": 0, "task.n_targets": 2}, kinect_px=(80, 60))
SHAPING_ONLY = RewardWeights(found=0.0, shaping_per_m=1.0, step_cost=0.0, bump=0.0)


def small_env(
    episode: EpisodeConfig = EPISODE, budget_steps: int = 30, reward: RewardWeights | None = None
) -> FinderSearchEnv:
    episode = override(episode, {"task.max_decision_steps": budget_steps})
    config = FinderSearchEnvConfig(episode=episode, reward=reward or RewardWeights())
    return FinderSearchEnv(config, render_mode="rgb_array")


def expert_action(env: FinderSearchEnv, lookahead_cells: int = 6) -> np.ndarray:
    """Steer the true pose down the ground-truth geodesic field of the remaining targets."""
    run = env.ground_truth
    assert run is not None
    field = np.minimum.reduce([run.goals.fields[t] for t in run.remaining])
    spec = run.goals.costmap.spec
    r, c = (int(v) for v in spec.world_to_cell(run.pose.x_m, run.pose.y_m))
    k = lookahead_cells
    r0, c0 = max(r - k, 0), max(c - k, 0)
    window = field[r0 : r + k + 1, c0 : c + k + 1]
    br, bc = np.unravel_index(int(np.argmin(window)), window.shape)
    x, y = spec.cell_to_world(r0 + int(br), c0 + int(bc))
    heading = math.atan2(float(y) - run.pose.y_m, float(x) - run.pose.x_m)
    err = math.atan2(math.sin(heading - run.pose.yaw_rad), math.cos(heading - run.pose.yaw_rad))
    linear = 0.25 * max(math.cos(err), 0.0) if abs(err) < 0.6 else 0.0
    return np.array([linear, float(np.clip(2.0 * err, -1.5, 1.5))], dtype=np.float32)


def facing_case(episode: EpisodeConfig = EPISODE, facing: bool = True) -> EpisodeConfig:
    """One target whose only instance is ~0.6 m ahead of the start (facing it) or behind it."""
    scene = build_scene(episode)
    counts: dict[str, int] = {}
    for o in scene.world.objects:
        counts[o.category] = counts.get(o.category, 0) + 1
    for category, indices in sorted(scene.reachable.items()):
        if counts[category] != 1:
            continue
        start = _start_near(scene, indices[0], facing)
        if start is not None:
            return override(episode, {"task.targets": (category,), "task.n_targets": 1, "task.start": start})
    raise AssertionError("no single-instance category with a free cell 0.5-0.7 m from it")


def _start_near(scene: EpisodeScene, index: int, facing: bool) -> Pose2D | None:
    obj = scene.world.objects[index]
    costmap = scene.costmap
    rows, cols = np.nonzero(~costmap.blocked & (costmap.clearance_m >= 0.3))
    x, y = costmap.spec.cell_to_world(rows, cols)
    d = footprint_distance_m(obj, x, y)
    ok = np.flatnonzero((d >= 0.5) & (d <= 0.7))
    if ok.size == 0:
        return None
    k = int(ok[np.argmin(np.abs(d[ok] - 0.6))])
    yaw = math.atan2(obj.pose.y_m - float(y[k]), obj.pose.x_m - float(x[k])) + (0.0 if facing else math.pi)
    return Pose2D(float(x[k]), float(y[k]), math.atan2(math.sin(yaw), math.cos(yaw)))
