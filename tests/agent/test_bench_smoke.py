"""The CI smoke suite: every registered method runs a short episode through `finder bench`."""

from __future__ import annotations

from pathlib import Path

import pytest

from finder.methods import METHODS
from twin.cli import main
from twin.trials.results_io import latest_rows, read_results


@pytest.mark.slow
def test_smoke_suite_runs_every_method_and_writes_the_report(tmp_path: Path) -> None:
    code = main(["bench", "--suite", "smoke", "--episodes", "1", "--workers", "2", "--steps", "12",
                 "--kinect", "160x120", "--out", str(tmp_path)])  # fmt: skip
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
