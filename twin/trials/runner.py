"""Batch runner: one episode per task over a serial, process-pool or Ray backend, resumable.

Every finished row is appended to a JSON-lines results file (flushed and fsync'd) as soon as it
arrives, so a killed batch loses at most the episodes in flight. A rerun with the same file skips
the (episode_id, method) pairs already there. A task that raises or times out becomes a failed row
(``error`` set) and the batch goes on.

The pool uses the ``spawn`` (default) or ``forkserver`` start method: each worker is a fresh
interpreter that creates its own resources (simulator clients, models) inside ``run_fn``; nothing is
inherited from the parent. ``run_fn`` and task payloads must therefore be picklable (a module-level
function or a ``functools.partial`` of one).
"""

from __future__ import annotations

import multiprocessing
import socket
import sys
import time
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, TextIO

from finder.errors import ConfigError
from twin.evaluation.row import ROW_SCHEMA, EpisodeRow
from twin.trials.errors import BackendUnavailableError
from twin.trials.execution import RunFn, TrialTask, execute, failed_row, hard_timeout_row
from twin.trials.progress import ProgressBar
from twin.trials.results_io import ResultsWriter, latest_rows, read_results

Backend = Literal["serial", "process", "ray"]
RAY_START_TIMEOUT_S = 120.0  # for the Ray workers to come up


@dataclass(frozen=True)
class RunnerConfig:
    backend: Backend = "serial"
    workers: int = 2  # pool size; on Ray: the CPUs of a local runtime (ignored when joining a cluster)
    address: str | None = None  # Ray only: "auto", "HOST:6379" or "ray://HOST:10001"; None = a local runtime
    timeout_s: float | None = None  # per episode; None = no limit
    hard_timeout_grace_s: float = 10.0  # pool watchdog: a worker silent this long past the timeout is killed
    start_method: Literal["spawn", "forkserver"] = "spawn"
    retry_failed: bool = False  # rerun pairs whose stored row has an error (the new row supersedes it)
    show_progress: bool = True
    fsync: bool = True

    def __post_init__(self) -> None:
        if self.backend not in ("serial", "process", "ray"):
            raise ConfigError(f"RunnerConfig.backend must be serial, process or ray, got {self.backend!r}")
        if self.workers < 1:
            raise ConfigError(f"RunnerConfig.workers must be >= 1, got {self.workers}")
        if self.timeout_s is not None and not self.timeout_s > 0:
            raise ConfigError(f"RunnerConfig.timeout_s must be > 0 or None, got {self.timeout_s}")
        if self.address is not None and self.backend != "ray":
            raise ConfigError(f"RunnerConfig.address is for the ray backend only, got backend {self.backend!r}")
        if self.start_method not in ("spawn", "forkserver"):
            raise ConfigError(f"RunnerConfig.start_method must be spawn or forkserver, got {self.start_method!r}")


@dataclass(frozen=True)
class RunReport:
    """What one ``run_trials`` call did; ``rows`` = every row in the file afterwards (latest per pair)."""

    ran: int
    skipped: int
    failed: int
    rows: tuple[EpisodeRow, ...] = field(repr=False)


Sink = Callable[[EpisodeRow], None]


def pending_tasks(
    tasks: Sequence[TrialTask], existing: Iterable[EpisodeRow], retry_failed: bool
) -> list[TrialTask]:
    """Tasks without a current stored row: none, one of an older schema (see ``EpisodeRow.schema``), or
    one that failed, with ``retry_failed``. A stored row of the same pair but another configuration hash
    (another budget, resolution, method setting or world file) is refused: the file belongs to another run."""
    keys = [t.key for t in tasks]
    if len(set(keys)) != len(keys):
        raise ConfigError("tasks contain duplicate (episode_id, method) pairs")
    stored = {r.key: r for r in latest_rows(existing) if r.schema == ROW_SCHEMA}
    clashes = [t for t in tasks if t.key in stored and None not in (t.config_hash, stored[t.key].config_hash)
               and t.config_hash != stored[t.key].config_hash]
    if clashes:
        first = clashes[0]
        raise ConfigError(
            f"the results file holds {len(clashes)} of these episodes run with another configuration (e.g. "
            f"{first.episode_id} / {first.method}: stored {stored[first.key].config_hash}, now {first.config_hash}): "
            "write to another --out, or remove the file to start over"
        )
    done = {key for key, r in stored.items() if not (retry_failed and r.failed)}
    return [t for t in tasks if t.key not in done]


def run_trials(
    tasks: Sequence[TrialTask],
    run_fn: RunFn,
    results_path: Path | str,
    config: RunnerConfig | None = None,
    *,
    stream: TextIO | None = None,
) -> RunReport:
    """Run every task not yet in ``results_path`` and append its row there."""
    config = config or RunnerConfig()
    existing = read_results(results_path)
    todo = pending_tasks(tasks, existing, config.retry_failed)
    bar = ProgressBar(len(todo), stream=stream, enabled=config.show_progress)
    failed = 0
    with ResultsWriter(results_path, fsync=config.fsync) as writer:
        if writer.torn_tail:
            print(f"{results_path}: its last line was half-written ({len(writer.torn_tail)} bytes, a run killed "
                  "mid-write): cut off, and that episode runs again", file=stream or sys.stderr)

        def sink(row: EpisodeRow) -> None:
            nonlocal failed
            writer.write(row)
            failed += int(row.failed)
            bar.update(failed=int(row.failed))

        if config.backend == "serial":
            _run_serial(todo, run_fn, config, sink)
        elif config.backend == "process":
            _run_pool(todo, run_fn, config, sink)
        else:
            _run_ray(todo, run_fn, config, sink)
    bar.close()
    rows = tuple(latest_rows(read_results(results_path)))
    return RunReport(ran=len(todo), skipped=len(tasks) - len(todo), failed=failed, rows=rows)


def _run_serial(todo: Sequence[TrialTask], run_fn: RunFn, config: RunnerConfig, sink: Sink) -> None:
    for task in todo:
        sink(execute(run_fn, task, config.timeout_s))


def _kill_pool(pool: ProcessPoolExecutor) -> None:
    # ProcessPoolExecutor cannot stop one busy worker; a hung one is terminated through its (private)
    # process table, then the pool is discarded and a fresh one takes the remaining tasks.
    processes: dict[Any, Any] = getattr(pool, "_processes", None) or {}
    for process in list(processes.values()):
        process.terminate()
    pool.shutdown(wait=True, cancel_futures=True)


def _run_pool(todo: Sequence[TrialTask], run_fn: RunFn, config: RunnerConfig, sink: Sink) -> None:
    context = multiprocessing.get_context(config.start_method)
    queue = list(reversed(todo))  # pop() from the end = original order
    attempts: dict[tuple[str, str], int] = {}
    hard_limit = None if config.timeout_s is None else config.timeout_s + config.hard_timeout_grace_s
    while queue:
        pool = ProcessPoolExecutor(max_workers=config.workers, mp_context=context)
        running: dict[Future[EpisodeRow], tuple[TrialTask, float]] = {}
        broken = False
        clean = False
        try:
            while (queue or running) and not broken:
                while queue and len(running) < config.workers:  # in-flight = workers: submit time ~ start time
                    task = queue.pop()
                    running[pool.submit(execute, run_fn, task, config.timeout_s)] = (task, time.monotonic())
                done, _ = wait(running, timeout=0.5, return_when=FIRST_COMPLETED)
                for future in done:
                    task, _started = running.pop(future)
                    try:
                        sink(future.result())
                    except BrokenProcessPool:
                        broken = _requeue(task, attempts, queue, sink, "worker process died")
                    except Exception as exc:  # e.g. an unpicklable result
                        sink(failed_row(task, f"{type(exc).__name__}: {exc}"))
                now = time.monotonic()
                for future, (task, started) in list(running.items()):
                    if hard_limit is not None and now - started > hard_limit:
                        running.pop(future)
                        sink(hard_timeout_row(task, now - started))
                        broken = True
            clean = True
        finally:
            queue.extend(task for task, _started in running.values())  # in flight in a broken pool: run again
            if broken or not clean:
                _kill_pool(pool)
            else:
                pool.shutdown(wait=True)


def _requeue(
    task: TrialTask, attempts: dict[tuple[str, str], int], queue: list[TrialTask], sink: Sink, reason: str
) -> bool:
    """A task whose worker died runs once more in a fresh pool; a second death records a failed row."""
    attempts[task.key] = attempts.get(task.key, 0) + 1
    if attempts[task.key] >= 2:
        sink(failed_row(task, f"WorkerDied: {reason}"))
    else:
        queue.append(task)
    return True


def _run_ray(todo: Sequence[TrialTask], run_fn: RunFn, config: RunnerConfig, sink: Sink) -> None:
    """One Ray actor per CPU (1 CPU each, ``_RayWorker``), one episode at a time each, rows written as
    they finish.

    A worker lives for the whole batch, so what its process caches (the text embedder, see
    ``twin.episode.resources``) loads once per worker. One silent past its timeout plus the grace is
    killed, its task recorded as failed and a fresh worker takes its place; a worker that dies runs its
    task once more on a fresh one, as in the pool.
    """
    if not todo:
        return
    try:
        import ray
    except ImportError as exc:
        raise BackendUnavailableError(
            "the 'ray' backend needs the ray package (pip install 'finder-twin[ray]'); use backend 'process' instead"
        ) from exc
    started_here = not ray.is_initialized()
    if started_here:
        if config.address is not None:
            _check_reachable(config.address)  # ray.init retries an unreachable head for minutes
        try:
            if config.address is None:
                ray.init(num_cpus=config.workers, include_dashboard=False, log_to_driver=False)
            else:
                ray.init(address=config.address, log_to_driver=False)
        except Exception as exc:  # no cluster at that address, a version mismatch, ...
            raise BackendUnavailableError(f"cannot start or join Ray at {config.address or 'local'}: {exc}") from exc
    try:
        capacity = max(1, int(ray.available_resources().get("CPU", config.workers)))  # free CPUs: a shared cluster
        _drain_ray(ray, todo, run_fn, config, sink, capacity)
    finally:
        if started_here:
            ray.shutdown()


def _check_reachable(address: str, timeout_s: float = 5.0) -> None:
    """A TCP connection to a ``HOST:PORT`` or ``ray://HOST:PORT`` address (``auto`` finds a local head itself)."""
    if address == "auto":
        return
    host, sep, port = address.removeprefix("ray://").rpartition(":")
    if not sep or not host or not port.isdigit():
        raise BackendUnavailableError(f"Ray address must be 'auto', HOST:PORT or ray://HOST:PORT, got {address!r}")
    try:
        socket.create_connection((host, int(port)), timeout=timeout_s).close()
    except OSError as exc:
        raise BackendUnavailableError(f"cannot reach a Ray head at {address}: {exc}") from exc


class _RayWorker:
    """A Ray actor: one long-lived worker process that runs one task at a time. The runner starts them
    (and waits until each is up) before handing out tasks, so a task's hard timeout counts from when
    it starts, not from a worker's start-up."""

    def ready(self) -> bool:
        return True

    def run(self, run_fn: RunFn, task: TrialTask, timeout_s: float | None) -> EpisodeRow:
        return execute(run_fn, task, timeout_s)


def _drain_ray(ray: Any, todo: Sequence[TrialTask], run_fn: RunFn, config: RunnerConfig, sink: Sink,
               capacity: int) -> None:
    actor = ray.remote(num_cpus=1)(_RayWorker)

    def start(n: int) -> list[Any]:
        workers = [actor.remote() for _ in range(n)]
        try:
            ray.get([w.ready.remote() for w in workers], timeout=RAY_START_TIMEOUT_S)
        except Exception as exc:
            raise BackendUnavailableError(f"Ray workers did not start within {RAY_START_TIMEOUT_S:g} s: {exc}") from exc
        return workers

    hard_limit = None if config.timeout_s is None else config.timeout_s + config.hard_timeout_grace_s
    queue = list(reversed(todo))
    idle = start(min(capacity, len(todo)))
    running: dict[Any, tuple[TrialTask, Any, float]] = {}
    attempts: dict[tuple[str, str], int] = {}
    try:
        _drain_actors(ray, run_fn, config, sink, queue, idle, running, attempts, start, hard_limit)
    finally:  # tasks still in flight (an error, Ctrl-C) have no row yet: a rerun resumes them
        for worker in idle + [w for _task, w, _started in running.values()]:
            ray.kill(worker)


def _drain_actors(ray: Any, run_fn: RunFn, config: RunnerConfig, sink: Sink, queue: list[TrialTask],
                  idle: list[Any], running: dict[Any, tuple[TrialTask, Any, float]],
                  attempts: dict[tuple[str, str], int], start: Callable[[int], list[Any]],
                  hard_limit: float | None) -> None:
    while queue or running:
        while queue and idle:
            task, worker = queue.pop(), idle.pop()
            running[worker.run.remote(run_fn, task, config.timeout_s)] = (task, worker, time.monotonic())
        ready, _ = ray.wait(list(running), num_returns=1, timeout=0.5)
        for ref in ready:
            task, worker, _started = running.pop(ref)
            try:
                sink(ray.get(ref))
                idle.append(worker)
            except ray.exceptions.RayActorError:  # died or unreachable: its task once more on a fresh one
                ray.kill(worker)
                _requeue(task, attempts, queue, sink, "Ray worker died")
                if queue:
                    idle.extend(start(1))
            except Exception as exc:  # e.g. a result that did not deserialise
                sink(failed_row(task, f"{type(exc).__name__}: {exc}"))
                idle.append(worker)
        now = time.monotonic()
        for ref, (task, worker, started) in list(running.items()):
            if hard_limit is not None and now - started > hard_limit:
                running.pop(ref)
                ray.kill(worker)
                sink(hard_timeout_row(task, now - started))
                if queue:
                    idle.extend(start(1))
