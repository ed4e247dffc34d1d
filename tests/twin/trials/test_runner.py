"""Runner: resume, failures, timeouts, torn result files, serial vs pool equivalence, progress bar."""

from __future__ import annotations

import dataclasses
import importlib.util
import io
import json
from pathlib import Path

import pytest

from finder.errors import ConfigError
from tests.twin.trials.tasks import demo_run_fn
from twin.evaluation.row import EpisodeRow
from twin.trials.errors import BackendUnavailableError, ResultsFileError
from twin.trials.execution import TrialTask
from twin.trials.progress import ProgressBar, format_duration
from twin.trials.results_io import ResultsWriter, read_results
from twin.trials.runner import RunnerConfig, run_trials

QUIET = RunnerConfig(show_progress=False, fsync=False)


def make_tasks(n: int, payloads: dict[int, str] | None = None) -> list[TrialTask]:
    payloads = payloads or {}
    return [TrialTask(f"ep{i:03d}", m, seed=i, num_targets=3, payload=payloads.get(i))
            for i in range(n) for m in ("finder", "vlfm")]


def test_resume_skips_finished_pairs(tmp_path: Path) -> None:
    calls: list[tuple[str, str]] = []

    def counting(task: TrialTask) -> EpisodeRow:
        calls.append(task.key)
        return demo_run_fn(task)

    path = tmp_path / "results.jsonl"
    tasks = make_tasks(3)
    first = run_trials(tasks[:4], counting, path, QUIET)
    assert first.ran == 4 and first.skipped == 0
    second = run_trials(tasks, counting, path, QUIET)
    assert second.ran == 2 and second.skipped == 4
    assert calls == [t.key for t in tasks]  # every pair ran exactly once
    assert len(read_results(path)) == 6
    third = run_trials(tasks, counting, path, QUIET)
    assert third.ran == 0 and len(calls) == 6


def test_rows_of_an_older_schema_are_run_again(tmp_path: Path) -> None:
    """A results file written before PPL used l of the found targets: its rows are superseded, not mixed."""
    import json

    path = tmp_path / "results.jsonl"
    tasks = make_tasks(1)
    run_trials(tasks, demo_run_fn, path, QUIET)
    old = [{k: v for k, v in json.loads(line).items() if k != "schema"} for line in path.read_text().splitlines()]
    path.write_text("".join(json.dumps(row) + "\n" for row in old))
    assert {r.schema for r in read_results(path)} == {1}
    report = run_trials(tasks, demo_run_fn, path, QUIET)
    assert report.ran == 2 and {r.schema for r in report.rows} == {2}


def test_raising_task_becomes_failed_row_and_batch_continues(tmp_path: Path) -> None:
    path = tmp_path / "r.jsonl"
    report = run_trials(make_tasks(3, {1: "raise"}), demo_run_fn, path, QUIET)
    assert report.ran == 6 and report.failed == 2
    failed = [r for r in report.rows if r.failed]
    assert {r.episode_id for r in failed} == {"ep001"}
    assert all("RuntimeError: boom in ep001" in (r.error or "") for r in failed)
    assert not any(r.success for r in failed)
    # retry_failed reruns only those pairs; the new (still failing) row supersedes the old one
    again = run_trials(make_tasks(3, {1: "raise"}), demo_run_fn, path, dataclasses.replace(QUIET, retry_failed=True))
    assert again.ran == 2 and len(again.rows) == 6


def test_timing_out_task_becomes_failed_row(tmp_path: Path) -> None:
    tasks = make_tasks(2, {0: "sleep"})[:3]
    report = run_trials(tasks, demo_run_fn, tmp_path / "r.jsonl", dataclasses.replace(QUIET, timeout_s=0.2))
    timed_out = [r for r in report.rows if r.failed]
    assert len(timed_out) == 2 and all("EpisodeTimeoutError" in (r.error or "") for r in timed_out)
    assert [r.episode_id for r in report.rows if not r.failed] == ["ep001"]


def _comparable(rows: tuple[EpisodeRow, ...]) -> set[tuple[object, ...]]:
    return {(r.episode_id, r.method, r.success, r.mspl, r.decision_steps, (r.error or "").split(":")[0])
            for r in rows}


@pytest.mark.slow
def test_two_worker_pool_gives_the_same_rows_as_serial(tmp_path: Path) -> None:
    tasks = make_tasks(4, {2: "raise", 3: "sleep"})
    config = dataclasses.replace(QUIET, timeout_s=0.5)
    serial = run_trials(tasks, demo_run_fn, tmp_path / "serial.jsonl", config)
    pool_config = dataclasses.replace(config, backend="process", workers=2, hard_timeout_grace_s=20.0)
    pooled = run_trials(tasks, demo_run_fn, tmp_path / "pool.jsonl", pool_config)
    assert len(pooled.rows) == len(tasks) and pooled.failed == serial.failed == 4
    assert _comparable(pooled.rows) == _comparable(serial.rows)


@pytest.mark.slow
def test_pool_watchdog_kills_a_hung_worker_and_finishes_the_rest(tmp_path: Path) -> None:
    # ep000 ignores SIGALRM: only the parent's hard timeout stops it. The limit counts from submission, so
    # it includes a spawned worker's start-up (about a second on a loaded 2-core machine): 2 s of grace.
    tasks = make_tasks(3, {0: "hang"})[:4]
    config = dataclasses.replace(QUIET, backend="process", workers=2, timeout_s=0.2, hard_timeout_grace_s=2.0)
    report = run_trials(tasks, demo_run_fn, tmp_path / "r.jsonl", config)
    assert len(report.rows) == 4
    hung = [r for r in report.rows if r.failed]
    assert {r.episode_id for r in hung} == {"ep000"} and all("hard timeout" in (r.error or "") for r in hung)


def test_torn_last_line_is_tolerated_and_earlier_rows_kept(tmp_path: Path) -> None:
    path = tmp_path / "r.jsonl"
    tasks = make_tasks(2)
    with ResultsWriter(path, fsync=False) as writer:
        for task in tasks[:2]:
            writer.write(demo_run_fn(task))
    with path.open("ab") as fh:
        fh.write(b'{"episode_id": "ep001", "meth')  # crash mid-write
    assert [r.key for r in read_results(path)] == [t.key for t in tasks[:2]]
    stream = io.StringIO()
    report = run_trials(tasks, demo_run_fn, path, QUIET, stream=stream)
    assert report.ran == 2 and report.skipped == 2
    assert len(read_results(path)) == 4 and path.read_bytes().endswith(b"}\n")
    assert "last line was half-written (29 bytes" in stream.getvalue()  # reported, not silently dropped


def test_a_complete_last_line_that_is_not_a_row_is_an_error_not_dropped(tmp_path: Path) -> None:
    """Only bytes after the last newline can be a write cut short; a whole line a newer version wrote (an
    unknown field) is not silently deleted."""
    path = tmp_path / "r.jsonl"
    tasks = make_tasks(1)
    run_trials(tasks, demo_run_fn, path, QUIET)
    with path.open("ab") as fh:
        fh.write(json.dumps({**demo_run_fn(tasks[0]).to_json_dict(), "from_the_future": 1}).encode() + b"\n")
    before = path.read_bytes()
    with pytest.raises(ResultsFileError, match="line 3"):
        run_trials(tasks, demo_run_fn, path, QUIET)
    assert path.read_bytes() == before


def test_rows_carry_the_configuration_hash_and_code_version(tmp_path: Path) -> None:
    path = tmp_path / "r.jsonl"
    tasks = [dataclasses.replace(t, config_hash=f"h{t.seed}") for t in make_tasks(2)]
    tasks[1] = dataclasses.replace(tasks[1], payload="raise")  # a failed row carries them too
    run_trials(tasks, demo_run_fn, path, QUIET)
    rows = {r.key: r for r in read_results(path)}
    assert [rows[t.key].config_hash for t in tasks] == ["h0", "h0", "h1", "h1"]
    assert rows[tasks[1].key].failed and all(r.code_version and r.code_version.startswith("0.") for r in rows.values())


def test_resuming_with_another_configuration_is_refused(tmp_path: Path) -> None:
    """Rows of another budget or setting under the same episode ids would pass for this run's: refused, and the
    file is left as it was."""
    path = tmp_path / "r.jsonl"
    tasks = [dataclasses.replace(t, config_hash="aaaa") for t in make_tasks(2)]
    run_trials(tasks[:2], demo_run_fn, path, QUIET)
    before = path.read_bytes()
    changed = [dataclasses.replace(t, config_hash="bbbb") for t in tasks]
    with pytest.raises(ConfigError, match="2 of these episodes run with another configuration"):
        run_trials(changed, demo_run_fn, path, QUIET)
    assert path.read_bytes() == before
    assert run_trials(tasks, demo_run_fn, path, QUIET).ran == 2  # the same configuration resumes


@pytest.mark.parametrize("field, value", [("success", "yes"), ("decision_steps", 1.5), ("targets", "tv"),
                                          ("mspl", "0.3"), ("stop_reason", "bored"), ("episode_id", 7),
                                          ("world_seed", True), ("found", [1, 2])])
def test_a_mistyped_row_names_its_field(field: str, value: object) -> None:
    good = demo_run_fn(make_tasks(1)[0]).to_json_dict()
    with pytest.raises(ValueError, match=repr(field)):
        EpisodeRow.from_json_dict({**good, field: value})
    assert EpisodeRow.from_json_dict(good) == demo_run_fn(make_tasks(1)[0])


def test_damage_before_the_last_line_is_an_error(tmp_path: Path) -> None:
    path = tmp_path / "r.jsonl"
    good = demo_run_fn(make_tasks(1)[0])
    with ResultsWriter(path, fsync=False) as writer:
        writer.write(good)
    with path.open("ab") as fh:
        fh.write(b"not json\n")
    with ResultsWriter(path, fsync=False) as writer:  # the tail is trimmed, so this would be fine ...
        writer.write(good)
    with path.open("r+b") as fh:  # ... but corrupt a middle line by hand
        data = fh.read()
        fh.seek(0)
        fh.write(b"garbage" + data[7:])
    with pytest.raises(ResultsFileError, match="line 1"):
        read_results(path)


@pytest.mark.skipif(importlib.util.find_spec("ray") is not None, reason="ray is installed")
def test_ray_backend_without_ray_is_a_clear_error(tmp_path: Path) -> None:
    with pytest.raises(BackendUnavailableError, match="ray"):
        run_trials(make_tasks(1), demo_run_fn, tmp_path / "r.jsonl", dataclasses.replace(QUIET, backend="ray"))


class FakeTty(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_bar_eta_on_tty_and_pipe() -> None:
    now = [0.0]
    tty = FakeTty()
    bar = ProgressBar(4, stream=tty, clock=lambda: now[0], min_interval_s=0.0)
    now[0] = 10.0
    bar.update()
    assert "1/4" in tty.getvalue() and "eta 0:30" in tty.getvalue() and tty.getvalue().startswith("\r")
    now[0] = 20.0
    bar.update(failed=1)
    assert "1 failed" in bar.line()
    pipe = io.StringIO()
    log = ProgressBar(100, stream=pipe, clock=lambda: now[0])
    for _ in range(100):
        log.update()
    assert pipe.getvalue().count("\n") == 10 and "\r" not in pipe.getvalue()
    assert format_duration(3725) == "1:02:05" and format_duration(float("inf")) == "?"
