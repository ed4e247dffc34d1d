"""Glue to the one-episode runner of the twin (``twin.episode.run``): tasks in, ``EpisodeRow`` rows out.

``twin.episode.run`` (and so pybullet) is imported only inside ``run_twin_episode``, i.e. in the worker
that runs the episode; each call builds its own simulator. A task's payload is the episode's
``EpisodeConfig``; its ``method`` is the row's label (a method name, or a profile such as
``rehearsal``); the twin draws the start and targets itself from ``(world_seed, seed)``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import TYPE_CHECKING

from finder.errors import ConfigError
from twin.config_files import override
from twin.evaluation.row import EpisodeRow
from twin.trials.execution import TrialTask
from twin.trials.provenance import config_hash

if TYPE_CHECKING:
    from twin.episode.config import EpisodeConfig


def twin_tasks(
    world_seeds: Sequence[int], episodes_per_world: int, methods: Sequence[str], n_targets: int = 3,
    base_config: EpisodeConfig | None = None,
) -> list[TrialTask[EpisodeConfig]]:
    """Tasks whose payload is ``base_config`` with the world seed, episode seed, K and method set."""
    from twin.episode.config import EpisodeConfig

    base = base_config if base_config is not None else EpisodeConfig()
    episodes = [override(base, {"world.seed": world_seed, "task.seed": n, "task.n_targets": n_targets})
                for world_seed in world_seeds for n in range(episodes_per_world)]
    return episode_tasks(episodes, methods)


def episode_tasks(episodes: Sequence[EpisodeConfig], methods: Sequence[str]) -> list[TrialTask[EpisodeConfig]]:
    """One task per (episode, method), episode-major: every method runs an episode before the next one starts,
    so a batch stopped early still pairs its rows."""
    tasks: list[TrialTask[EpisodeConfig]] = []
    for episode in episodes:
        k = episode.task.n_targets if episode.task.targets is None else len(episode.task.targets)
        for method in methods:
            config = override(episode, {"method.name": method})
            tasks.append(TrialTask(config.episode_id, method, seed=config.task.seed, num_targets=k, payload=config,
                                   config_hash=config_hash(config)))
    return tasks


def run_twin_episode(task: TrialTask[EpisodeConfig]) -> EpisodeRow:
    """``run_fn`` for the runner: one simulated episode per call (picklable: a module-level function)."""
    from threadpoolctl import threadpool_limits

    from twin.episode.run import run_episode

    # One BLAS thread per episode: workers already fill the cores, and small products stall when
    # OpenBLAS spreads them over threads (measured in the mapping benchmark).
    if task.payload is None:
        raise ConfigError(f"task {task.key} has no EpisodeConfig payload")
    with threadpool_limits(limits=1):
        return dataclasses.replace(run_episode(task.payload), episode_id=task.episode_id, method=task.method)
