"""``kill -9`` a ``finder bench`` mid-run, then run it again: it resumes, no row is lost or duplicated, and a
half-written last line is cut off and reported."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]
BENCH = ["bench", "--suite", "smoke", "--methods", "oracle", "random_walk", "--episodes", "3", "--steps", "10",
         "--workers", "1", "--kinect", "80x60"]
DEADLINE_S = 300.0  # generous bound so that a hang fails the test instead of CI


def _bench(out: Path) -> subprocess.Popen[str]:
    code = "import sys; from twin.cli import main; sys.exit(main(sys.argv[1:]))"
    return subprocess.Popen([sys.executable, "-c", code, *BENCH, "--out", str(out)], cwd=ROOT, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True)


def _lines(path: Path) -> list[str]:
    return path.read_text(encoding="utf-8").splitlines() if path.exists() else []


@pytest.mark.slow
def test_kill_minus_nine_then_rerun_resumes_without_loss_or_duplicates(tmp_path: Path) -> None:
    results = tmp_path / "results_semantic.jsonl"
    proc = _bench(tmp_path)
    start = time.monotonic()
    while len(_lines(results)) < 2 and proc.poll() is None and time.monotonic() - start < DEADLINE_S:
        time.sleep(0.05)
    assert proc.poll() is None, f"the run ended before it could be killed: {proc.communicate()}"
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(timeout=30)
    kept = _lines(results)
    assert 2 <= len(kept) < 6
    with results.open("ab") as fh:  # what a kill in the middle of a write leaves behind
        fh.write(b'{"episode_id": "w10000-e000-k1", "method": "ora')

    again = _bench(tmp_path)
    stdout, stderr = again.communicate(timeout=DEADLINE_S)
    assert again.returncode == 0, stderr
    assert "last line was half-written" in stderr
    assert f"skipped {len(kept)} already done" in stdout
    final = _lines(results)
    assert final[: len(kept)] == kept  # every row written before the kill survives, unchanged
    keys = [(row["episode_id"], row["method"]) for row in map(json.loads, final)]
    assert len(keys) == 6 and len(set(keys)) == 6  # one row per (episode, method): none lost, none twice
    assert all(json.loads(line)["config_hash"] for line in final)
