"""Gymnasium conformance and the API edges of twin/FinderSearch-v0."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

from gymnasium.error import ResetNeeded  # noqa: E402
from gymnasium.utils.env_checker import check_env  # noqa: E402

from finder.errors import ConfigError  # noqa: E402
from finder.vocabulary import VOCABULARY  # noqa: E402
from tests.twin.gym.helpers import EPISODE, small_env  # noqa: E402
from twin.config_files import override  # noqa: E402
from twin.gym.env import ENV_ID, FinderSearchEnv, FinderSearchEnvConfig  # noqa: E402

pytestmark = pytest.mark.sim


def test_check_env_passes_through_make() -> None:
    config = FinderSearchEnvConfig(episode=override(EPISODE, {"task.max_decision_steps": 10}))
    env = gymnasium.make(ENV_ID, config=config, render_mode="rgb_array")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # advice only: non-normalised action Box, unbounded odometry
            check_env(env.unwrapped)
    finally:
        env.close()


def test_module_prefixed_id_and_spaces() -> None:
    env = gymnasium.make("twin.gym.env:" + ENV_ID, config=FinderSearchEnvConfig(episode=EPISODE))
    try:
        space = env.observation_space
        assert space["rgb"].shape == (60, 80, 3) and space["rgb"].dtype == np.uint8
        assert space["depth"].shape == (60, 80) and space["depth"].dtype == np.float32
        assert space["odometry"].shape == (3,) and space["remaining"].n == len(VOCABULARY)
        assert np.allclose(env.action_space.high, [0.7, np.pi]) and np.allclose(env.action_space.low, [-0.7, -np.pi])
        obs, info = env.reset(seed=2)
        assert obs in space
        assert int(obs["remaining"].sum()) == 2 and info["remaining"] == info["targets"]
        names = {VOCABULARY[i].name for i in np.flatnonzero(obs["remaining"])}
        assert names == set(info["targets"])
    finally:
        env.close()


def test_close_is_safe_twice_and_step_needs_reset() -> None:
    env = small_env()
    env.close()  # before any reset
    with pytest.raises(ResetNeeded):
        env.step(np.zeros(2, np.float32))
    env.reset(seed=0)
    env.close()
    env.close()
    with pytest.raises(ResetNeeded):
        env.render()


@pytest.mark.parametrize(
    ("options", "match"),
    [
        ({"world_sed": 3}, "unknown reset options"),
        ({"n_targets": "2"}, "must be an int"),
        ({"world_seed": True}, "must be an int"),
        ({"n_targets": 0}, "n_targets >= 1"),
        ({"n_targets": 40}, "reachable target categories"),
    ],
)
def test_bad_options_raise_a_clear_error_and_keep_the_episode(options: dict[str, object], match: str) -> None:
    env = small_env()
    try:
        env.reset(seed=0)
        with pytest.raises(ConfigError, match=match):
            env.reset(seed=0, options=options)
        env.step(np.zeros(2, np.float32))  # the previous episode still runs
    finally:
        env.close()


def test_options_override_world_and_target_count() -> None:
    env = small_env()
    try:
        _, info = env.reset(seed=0, options={"world_seed": 2, "n_targets": 1})
        assert info["world_seed"] == 2 and len(info["targets"]) == 1
        _, info = env.reset(seed=0)  # options hold for one reset only
        assert info["world_seed"] == 1 and len(info["targets"]) == 2
    finally:
        env.close()


def test_render_actions_and_truncation() -> None:
    env = small_env(budget_steps=3)
    try:
        obs, _ = env.reset(seed=4)
        frame = env.render()
        assert frame is not None and np.array_equal(frame, obs["rgb"])
        with pytest.raises(ConfigError, match="2 finite numbers"):
            env.step(np.array([0.1, np.nan], np.float32))
        flags = [env.step(np.array([5.0, 0.0], np.float32))[2:4] for _ in range(3)]  # clipped to 0.7 m/s
        assert flags[-1] == (False, True) and all(f == (False, False) for f in flags[:-1])
    finally:
        env.close()
    with pytest.warns(UserWarning, match="render_mode=None"):
        assert FinderSearchEnv(FinderSearchEnvConfig(episode=EPISODE)).render() is None


def test_the_label_observation_paints_the_episodes_detector() -> None:
    """Opt-in: ``labels`` holds per pixel the vocabulary index of what the detector saw (here the
    ground-truth camera, so every label is a category of the house), -1 elsewhere; the space contains it."""
    from dataclasses import replace

    from twin.gym.env import _CATEGORY_INDEX

    env = small_env(budget_steps=3)
    env = type(env)(replace(env.config, label_observation=True))
    try:
        obs, _ = env.reset(seed=0)
        assert env.observation_space.contains(obs)
        labels = np.asarray(obs["labels"], dtype=np.int16)
        assert labels.shape == obs["depth"].shape and (labels >= 0).any() and (labels == -1).any()
        run = env.ground_truth
        assert run is not None
        in_house = {_CATEGORY_INDEX[o.category] for o in run.scene.world.objects}
        assert set(np.unique(labels[labels >= 0]).tolist()) <= in_house
        obs, *_ = env.step(np.zeros(2, dtype=np.float32))
        assert env.observation_space.contains(obs)
    finally:
        env.close()
