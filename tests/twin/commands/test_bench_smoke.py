"""The CI smoke suite: every registered method runs a short episode through `finder bench`."""

from __future__ import annotations

from pathlib import Path

import pytest

from finder.method_config import METHODS
from twin.cli import main
from twin.trials.results_io import latest_rows, read_results


@pytest.mark.slow
def test_smoke_suite_runs_every_method_and_writes_the_report(tmp_path: Path) -> None:
    code = main(["bench", "--suite", "smoke", "--episodes", "1", "--workers", "2", "--steps", "12",
                 "--kinect", "160x120", "--out", str(tmp_path)])
    assert code == 0
    rows = latest_rows(read_results(tmp_path / "results_semantic.jsonl"))
    assert {r.method for r in rows} == set(METHODS)
    assert all(r.error is None for r in rows), [r.error for r in rows if r.error]
    assert all(0 < r.decision_steps <= 12 for r in rows)
    table = (tmp_path / "smoke" / "table.md").read_text()
    assert all(name in table for name in METHODS)
    assert (tmp_path / "smoke" / "significance.md").is_file()


def test_bad_bench_arguments_are_one_sentence(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "never-written"
    assert main(["bench", "--kinect", "big", "--out", str(out)]) == 2
    assert "--kinect must look like 320x240" in capsys.readouterr().err
    assert not out.exists()  # rejected before anything is written


def test_table1_runs_the_datasets_episodes(tmp_path: Path) -> None:
    """``--dataset`` (here the shipped default) decides the episodes: ids are the dataset's test houses."""
    from twin.commands.bench import suite_tasks
    from twin.trials.dataset import load_dataset

    tasks = suite_tasks("table1", 3, "shuffled", 10, 1, ("finder", "oracle"), split="test")
    episodes = load_dataset("houses-v1-shuffled").episodes("test", 3, 1)
    assert [t.episode_id for t in tasks] == [f"w{e.world_seed}-e000-k3" for e in episodes for _ in range(2)]
    assert all(t.payload is not None and t.payload.task.targets == e.targets
               for t, e in zip(tasks, [e for e in episodes for _ in range(2)], strict=True))


@pytest.mark.parametrize(("args", "message"), [
    (["--dataset", "houses-v0"], "shipped datasets: furnished-v1-semantic, houses-v1-semantic"),
    (["--dataset", "houses-v1-shuffled"], "run it with --layout shuffled"),
    (["--episodes", "101"], "holds 100 episodes"),
    (["--suite", "scale", "--dataset", "houses-v1"], "--dataset is for table1 and ablation"),
    (["--address", "auto"], "give --backend ray"),
])
def test_bad_dataset_and_backend_arguments(tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str],
                                           message: str) -> None:
    assert main(["bench", "--out", str(tmp_path / "out"), *args]) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_finder_dataset_makes_and_shows_a_dataset(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "d.json"
    assert main(["dataset", "--make", "mine", "--val", "1", "--test", "0", "--out", str(out)]) == 0
    assert main(["dataset", "--show", str(out)]) == 0
    assert "val: 1 episodes, houses 0-0, K = [3]" in capsys.readouterr().out
    assert main(["dataset", "--make", "mine", "--val", "1"]) == 2  # no --out
