"""benchmarks/perception_gap.py on hand-built results files: pairing across detectors and the McNemar gaps."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from finder.types import StopReason
from tests.benchmarks.benchmark_scripts import load_benchmark
from tests.benchmarks.test_paired_table import row
from twin.trials.results_io import ResultsWriter


def write(path: Path, successes: list[bool]) -> str:
    with ResultsWriter(path, fsync=False) as writer:
        for i, ok in enumerate(successes):
            writer.write(row(f"e{i}", "m", ok, StopReason.ALL_FOUND if ok else StopReason.BUDGET))
    return str(path)


def test_each_detector_is_paired_with_the_reference_and_with_the_detectors_before_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    perfect = write(tmp_path / "perfect.jsonl", [True, True, True, True, True])  # e4: only this detector ran it
    calibrated = write(tmp_path / "calibrated.jsonl", [True, False, False, False])
    ssd = write(tmp_path / "ssd.jsonl", [False, False, False, True])
    monkeypatch.setattr(sys, "argv", ["perception_gap.py", f"perfect={perfect}", f"calibrated={calibrated}",
                                      f"ssd={ssd}"])
    assert load_benchmark("perception_gap").main() == 0
    out = capsys.readouterr().out
    assert out.startswith("4 paired episodes (e0, e1, e2, e3)")
    # ssd against perfect: 3 episodes lost, none gained; two-sided exact binomial 2 * 0.5**3 = 0.25
    assert "| m | ssd | 25.0% | 0.125 | 0.62 | 0 / 0 | 0.0 | +75.0 pts (3 lost, 0 gained; p = 0.25) |" in out
    assert "| m | calibrated | 25.0% | 0.125 | 0.62 | 0 / 0 | 0.0 | +75.0 pts (3 lost, 0 gained; p = 0.25) |" in out
    # ssd against calibrated: e0 lost, e3 gained
    assert "| m | 25.0% | 25.0% | +0.0 pts (1 lost, 1 gained; p = 1) | 0 / 0 | 0 / 0 |" in out


def test_the_gap_text_counts_lost_and_gained_episodes() -> None:
    gap = load_benchmark("perception_gap").sr_gap
    assert gap([True] * 6, [False] * 6) == "+100.0 pts (6 lost, 0 gained; p = 0.031)"  # 2 * 0.5**6
    assert gap([False, True], [True, True]) == "-50.0 pts (0 lost, 1 gained; p = 1)"
