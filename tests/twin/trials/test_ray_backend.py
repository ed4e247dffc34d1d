"""The Ray backend on a local runtime: the same rows as the serial backend, failures and hangs handled.

One local Ray runtime (2 CPUs) serves the whole module; the runner does not shut down a runtime it
did not start.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from pathlib import Path

import pytest

from tests.twin.trials.tasks import demo_run_fn
from twin.evaluation.row import EpisodeRow
from twin.trials.errors import BackendUnavailableError
from twin.trials.execution import TrialTask
from twin.trials.runner import RunnerConfig, run_trials

pytestmark = pytest.mark.slow

ray = pytest.importorskip("ray")

QUIET = RunnerConfig(show_progress=False, fsync=False)
RAY = dataclasses.replace(QUIET, backend="ray", workers=2)


@pytest.fixture(scope="module", autouse=True)
def local_ray() -> Iterator[None]:
    root = str(Path(__file__).resolve().parents[3])  # workers import tests.twin.trials.tasks from the checkout
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False,
             runtime_env={"env_vars": {"PYTHONPATH": root}})
    yield
    ray.shutdown()


def _tasks(n: int, payloads: dict[int, str]) -> list[TrialTask]:
    return [TrialTask(f"ep{i:03d}", "finder", seed=i, num_targets=3, payload=payloads.get(i)) for i in range(n)]


def _without_wall_time(rows: tuple[EpisodeRow, ...]) -> set[EpisodeRow]:
    return {dataclasses.replace(r, wall_time_s=0.0, error=(r.error or "").split(":")[0] or None) for r in rows}


def test_ray_rows_equal_serial_rows_with_failures_and_timeouts_and_resume(tmp_path: Path) -> None:
    tasks = _tasks(5, {1: "raise", 3: "sleep"})
    serial = run_trials(tasks, demo_run_fn, tmp_path / "serial.jsonl", dataclasses.replace(QUIET, timeout_s=1.0))
    on_ray = run_trials(tasks, demo_run_fn, tmp_path / "ray.jsonl", dataclasses.replace(RAY, timeout_s=1.0))
    assert on_ray.ran == 5 and on_ray.failed == serial.failed == 2
    assert _without_wall_time(on_ray.rows) == _without_wall_time(serial.rows)
    assert "EpisodeTimeoutError" in (next(r for r in on_ray.rows if r.episode_id == "ep003").error or "")
    again = run_trials(_tasks(6, {1: "raise", 3: "sleep"}), demo_run_fn, tmp_path / "ray.jsonl",
                       dataclasses.replace(RAY, timeout_s=1.0))  # resumed: only the new task runs
    assert again.ran == 1 and again.skipped == 5 and len(again.rows) == 6


def test_ray_cancels_a_task_that_ignores_its_timeout(tmp_path: Path) -> None:
    config = dataclasses.replace(RAY, timeout_s=0.2, hard_timeout_grace_s=3.0)
    report = run_trials(_tasks(3, {0: "hang"}), demo_run_fn, tmp_path / "r.jsonl", config)
    assert len(report.rows) == 3
    failed = {r.episode_id: r.error or "" for r in report.rows if r.failed}
    assert list(failed) == ["ep000"] and "hard timeout" in failed["ep000"]


def test_two_twin_episodes_on_ray_equal_the_serial_backend(tmp_path: Path) -> None:
    """The CI check of the cluster path: real episodes, every field but wall time identical to the same
    episodes run in this process (the process backend's own equality is tested with the runner)."""
    from twin.commands.bench import suite_tasks
    from twin.trials.twin_tasks import run_twin_episode

    tasks = suite_tasks("smoke", 1, "semantic", 25, 0, ("finder", "vlfm"), (80, 60))
    serial = run_trials(tasks, run_twin_episode, tmp_path / "serial.jsonl", QUIET)
    on_ray = run_trials(tasks, run_twin_episode, tmp_path / "ray.jsonl", RAY)
    assert serial.failed == on_ray.failed == 0
    assert _without_wall_time(on_ray.rows) == _without_wall_time(serial.rows)


def test_an_unreachable_cluster_is_a_clear_error(tmp_path: Path) -> None:
    """Last in the module: it leaves the local runtime shut down (the runner must start Ray itself to try the
    address), which the module's fixture then does not mind."""
    ray.shutdown()
    config = dataclasses.replace(RAY, address="127.0.0.1:1")
    with pytest.raises(BackendUnavailableError, match=r"127\.0\.0\.1:1"):
        run_trials(_tasks(1, {}), demo_run_fn, tmp_path / "r.jsonl", config)
