"""A recorded episode: every decision step of a real twin episode lands in the MCAP file."""

from __future__ import annotations

from pathlib import Path

import pytest

pytest.importorskip("mcap")

from twin.config_files import override
from twin.episode.config import EpisodeConfig
from twin.episode.run import run_episode
from twin.recording.mcap_reader import channel_summaries, read_messages
from twin.sim.kinect_config import KinectConfig

STEPS = 12


def small_episode(steps: int) -> EpisodeConfig:
    return override(EpisodeConfig(), {"world.seed": 1, "task.max_decision_steps": steps,
                                      "robot.turtlebot.kinect": KinectConfig(width_px=80, height_px=60),
                                      "perception.text_embedder": "hashing"})


@pytest.mark.slow
def test_recorded_episode_has_every_channel_per_decision(tmp_path: Path) -> None:
    path = tmp_path / "episode.mcap"
    config = small_episode(STEPS)
    result = run_episode(config, path)
    counts = {topic: c.message_count for topic, c in channel_summaries(path).items()}
    per_step = ["/tf", "/camera/rgb/compressed", "/camera/depth", "/camera/calibration", "/detections",
                "/map/occupancy", "/map/unified", "/map/semantic", "/frontiers"]
    assert all(counts[t] == result.decision_steps == STEPS for t in per_step), counts
    assert counts["/metrics"] == 1
    assert any(t.startswith("/map/score/") for t in counts)
    (metrics,) = [m.value for m in read_messages(path, ["/metrics"])]
    assert metrics["decision_steps"] == STEPS and metrics["targets"] == list(result.targets)


def test_finder_view_summarises_a_recording(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from twin.cli import main

    path = tmp_path / "e.mcap"
    config = small_episode(3)
    run_episode(config, path)
    assert main(["view", str(path)]) == 0
    out = capsys.readouterr().out
    assert "/camera/rgb/compressed" in out and '"decision_steps": 3' in out
    assert main(["view", str(tmp_path / "missing.mcap")]) == 2
