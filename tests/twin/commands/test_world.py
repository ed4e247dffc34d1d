from __future__ import annotations

from pathlib import Path

import pytest

from twin.cli import main
from worlds.io import load_world


def test_world_command_writes_json_and_plan(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out, png = tmp_path / "house.json", tmp_path / "house.png"
    assert main(["world", "--seed", "4", "--assets", "primitive", "--rooms", "living_room,kitchen,bathroom,bedroom",
                 "--out", str(out), "--png", str(png)]) == 0
    world = load_world(out)
    assert sorted(r.room_type for r in world.rooms) == ["bathroom", "bedroom", "kitchen", "living room"]
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
    assert "4 rooms" in capsys.readouterr().out


def test_world_command_shuffled_and_preset(tmp_path: Path) -> None:
    assert main(["world", "--seed", "4", "--layout", "shuffled", "--assets", "primitive",
                 "--out", str(tmp_path / "s.json")]) == 0
    assert load_world(tmp_path / "s.json").metadata.layout == "shuffled"
    assert main(["world", "--preset", "lab", "--assets", "primitive", "--out", str(tmp_path / "lab.json")]) == 0
    assert load_world(tmp_path / "lab.json").metadata.name == "lab"


def test_world_command_errors_are_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["world", "--seed", "1", "--rooms", "ballroom", "--assets", "primitive"]) == 2
    assert "unknown room type" in capsys.readouterr().err
    bad = tmp_path / "bad.json"
    bad.write_text("{")
    assert main(["world", "--load", str(bad)]) == 2
    assert "malformed JSON" in capsys.readouterr().err


def test_credits_lists_converted_models(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["world", "--credits", "--cache-dir", str(tmp_path)]) == 0
    assert "No Sweet Home 3D models" in capsys.readouterr().out
