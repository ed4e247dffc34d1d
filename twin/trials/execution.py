"""Running one task safely: a per-episode timeout and exceptions turned into failed rows.

``execute`` is what every backend calls (in-process, in a pool worker, or in a Ray task), so the
behaviour on errors is the same everywhere. The timeout uses ``SIGALRM`` where the task runs on a
process's main thread (serial runs and pool workers on POSIX); the pool backend adds a hard watchdog
in the parent for code that never returns to the interpreter.
"""

from __future__ import annotations

import dataclasses
import signal
import threading
import time
import traceback
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from types import FrameType
from typing import Any, Generic, TypeVar

from twin.evaluation.row import EpisodeRow
from twin.trials.provenance import code_version

PayloadT = TypeVar("PayloadT")


@dataclass(frozen=True)
class TrialTask(Generic[PayloadT]):
    """One (episode, method) to run. ``payload`` is what ``run_fn`` needs (the twin's: an ``EpisodeConfig``);
    it must be picklable for the process and Ray backends."""

    episode_id: str
    method: str
    seed: int = 0
    num_targets: int = 0
    payload: PayloadT | None = None
    config_hash: str | None = None  # of the payload: a stored row of another configuration is not this task's

    @property
    def key(self) -> tuple[str, str]:
        return (self.episode_id, self.method)


RunFn = Callable[[TrialTask[Any]], EpisodeRow]  # the runner passes payloads through untouched


class EpisodeTimeoutError(Exception):
    """Raised inside a task that ran longer than its per-episode timeout."""


def _alarm_available() -> bool:
    return hasattr(signal, "SIGALRM") and threading.current_thread() is threading.main_thread()


@contextmanager
def _deadline(timeout_s: float | None) -> Iterator[None]:
    if timeout_s is None or not _alarm_available():
        yield
        return

    def _on_alarm(signum: int, frame: FrameType | None) -> None:
        raise EpisodeTimeoutError(f"episode exceeded its timeout of {timeout_s:g} s")

    previous = signal.signal(signal.SIGALRM, _on_alarm)
    signal.setitimer(signal.ITIMER_REAL, timeout_s)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, previous)


def describe_error(exc: BaseException) -> str:
    """``'TypeName: message'`` plus the innermost frame, short enough for one JSON field."""
    frames = traceback.extract_tb(exc.__traceback__)
    where = f" (at {frames[-1].filename}:{frames[-1].lineno})" if frames else ""
    return f"{type(exc).__name__}: {exc}{where}"


def _stamped(row: EpisodeRow, task: TrialTask) -> EpisodeRow:
    """``row`` with the task's configuration hash and the version of the code that ran it."""
    return dataclasses.replace(row, config_hash=task.config_hash, code_version=code_version())


def failed_row(task: TrialTask, error: str, wall_time_s: float = 0.0) -> EpisodeRow:
    """The row of a task that produced none of its own (it raised, timed out, returned something else, its
    result was lost or its worker died or hung): an unsuccessful episode, stamped like every other row."""
    row = EpisodeRow.crashed(task.episode_id, task.method, error, wall_time_s=wall_time_s, num_targets=task.num_targets)
    return _stamped(row, task)


def hard_timeout_row(task: TrialTask, elapsed_s: float) -> EpisodeRow:
    """The row of a task whose worker the runner killed: silent past the per-episode timeout and its grace."""
    return failed_row(task, f"EpisodeTimeoutError: worker unresponsive {elapsed_s:.1f} s (hard timeout)", elapsed_s)


def execute(run_fn: RunFn, task: TrialTask, timeout_s: float | None = None) -> EpisodeRow:
    """``run_fn(task)``, or a failed row when it raises, times out or returns a row for another task; either
    stamped with the task's configuration hash and the code version."""
    start = time.perf_counter()
    try:
        with _deadline(timeout_s):
            row = run_fn(task)
    except Exception as exc:  # an episode's failure must not stop the batch
        return failed_row(task, describe_error(exc), time.perf_counter() - start)
    if not isinstance(row, EpisodeRow) or row.key != task.key:
        got = row.key if isinstance(row, EpisodeRow) else type(row).__name__
        return failed_row(task, f"run_fn returned {got} for task {task.key}", time.perf_counter() - start)
    return _stamped(row, task)
