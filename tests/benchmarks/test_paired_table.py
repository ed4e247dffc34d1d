"""benchmarks/paired_table.py on a hand-built results file: pairing, false claims, failures, the tests."""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import pytest

from finder.types import StopReason
from tests.benchmarks.benchmark_scripts import load_benchmark
from twin.evaluation.row import EpisodeRow
from twin.trials.results_io import ResultsWriter, code_versions_line


def row(episode: str, method: str, success: bool, stop: StopReason, false_claims: tuple[str, ...] = (),
        error: str | None = None) -> EpisodeRow:
    return EpisodeRow(
        episode_id=episode, method=method, success=success, progress=1.0 if success else 0.5,
        mspl=0.5 if success else 0.0, ppl=0.5, path_length_m=10.0, optimal_length_m=5.0,
        decision_steps=100 if success else 1000, sim_time_s=40.0, wall_time_s=1.0, error=error,
        num_targets=2, false_claims=false_claims, stop_reason=None if error else stop,
    )


def test_the_table_pairs_episodes_and_counts_false_claims_and_why_failures_ended(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    rows = [
        row("e0", "a", True, StopReason.ALL_FOUND), row("e0", "b", False, StopReason.BUDGET),
        row("e1", "a", True, StopReason.ALL_FOUND), row("e1", "b", False, StopReason.ALL_FOUND, ("bed", "tv")),
        row("e2", "a", False, StopReason.NO_FRONTIER), row("e2", "b", True, StopReason.ALL_FOUND),
        row("e3", "a", True, StopReason.ALL_FOUND), row("e3", "b", True, StopReason.ALL_FOUND, error="crash"),
    ]
    path = tmp_path / "results.jsonl"
    with ResultsWriter(path, fsync=False) as writer:
        for r in rows:
            writer.write(r)
    monkeypatch.setattr(sys, "argv", ["paired_table.py", str(path), "--reference", "a"])
    assert load_benchmark("paired_table").main() == 0
    out = capsys.readouterr().out
    assert out.startswith("3 paired episodes, 2 methods (1 crashed rows left out)")  # e3 left out: b crashed
    assert "code versions of the counted rows: unrecorded (6)" in out and "WARNING" not in out
    table = {line.split(" | ")[0]: line.split(" | ") for line in out.splitlines() if line.startswith("| a |")
             or line.startswith("| b |")}
    assert table["| a"][1].startswith("66.7%") and table["| b"][1].startswith("33.3%")
    assert table["| a"][-1] == "0 |" and table["| b"][-1] == "1 |"  # episodes with a false claim, not claims
    lines = out.splitlines()
    assert "- a: 1 no_frontier" in lines and "- b: 1 all_found (false claim), 1 budget" in lines
    assert "- b: SR 66.7% vs 33.3% (2 only a, 1 only b), p = 1;" in out


def test_rows_of_several_code_versions_are_named_and_warned_about() -> None:
    rows = [dataclasses.replace(row(f"e{i}", "a", True, StopReason.ALL_FOUND), code_version=v)
            for i, v in enumerate(["0.1.0+gaaa", "0.1.0+gaaa", "0.1.0+gbbb"])]
    line = code_versions_line(rows)
    assert line.startswith("code versions of the counted rows: 0.1.0+gaaa (2), 0.1.0+gbbb (1)\nWARNING:")
    assert "WARNING" not in code_versions_line(rows[:2])
