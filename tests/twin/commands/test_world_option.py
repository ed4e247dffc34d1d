"""``--world FILE.json`` in every command, the Gymnasium env's ``world_file`` option, and the lab preset as a
shipped world file loaded like any other."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from finder.errors import ConfigError
from twin.cli import main
from twin.config_files import override
from twin.episode.config import EpisodeConfig
from twin.episode.scene import build_scene, episode_world
from twin.trials.results_io import latest_rows, read_results
from worlds.assets.catalog import primitive_catalog
from worlds.generator import generate_world
from worlds.io import save_world, world_to_dict
from worlds.presets import preset_path
from worlds.validation import WorldFileError

FAST = ["--steps", "8", "--kinect", "80x60", "--workers", "1"]


@pytest.fixture(scope="module")
def worlds_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("my_buildings")
    for seed, name in ((3, "office"), (5, "flat")):
        save_world(generate_world(seed), folder / f"{name}.json")
    (folder / "notes.json").write_text('{"format": "something-else"}')  # not a world file: skipped
    return folder


def test_the_lab_preset_is_the_shipped_world_file() -> None:
    config = override(EpisodeConfig(), {"world.preset": "lab"})
    from_preset = episode_world(config.world, primitive_catalog())
    from_file = episode_world(override(EpisodeConfig(), {"world.file": str(preset_path("lab"))}).world,
                              primitive_catalog())
    assert from_preset == from_file and from_preset.metadata.name == "lab"
    assert config.episode_id == "lab-e000-k3"


def test_an_episode_in_a_world_file_is_named_by_the_file(worlds_dir: Path) -> None:
    config = override(EpisodeConfig(), {"world.file": str(worlds_dir / "office.json"), "task.seed": 2,
                                        "evaluation.compute_optimal": False})
    scene = build_scene(config)
    assert config.episode_id == "office-e002-k3" and scene.world == generate_world(3)


@pytest.mark.slow
def test_a_start_in_a_wall_or_an_absent_target_is_one_sentence(worlds_dir: Path) -> None:
    from finder.types import Pose2D

    base = override(EpisodeConfig(), {"world.file": str(worlds_dir / "office.json"),
                                      "evaluation.compute_optimal": False})
    with pytest.raises(ConfigError, match=r"the start \(-50.00, 0.00\) lies in an obstacle.*world office"):
        build_scene(override(base, {"task.start": Pose2D(-50.0, 0.0, 0.0)}))
    from finder.vocabulary import VOCABULARY

    absent = next(c.name for c in VOCABULARY if c.name not in {o.category for o in generate_world(3).objects})
    with pytest.raises(ConfigError, match=r"no reachable instance in world office"):
        build_scene(override(base, {"task.targets": (absent,)}))


@pytest.mark.slow
def test_bench_runs_a_folder_of_world_files_and_resumes(worlds_dir: Path, tmp_path: Path,
                                                        capsys: pytest.CaptureFixture[str]) -> None:
    args = ["bench", "--world", str(worlds_dir), "--methods", "oracle", "--episodes", "2", *FAST, "--out",
            str(tmp_path)]
    assert main(args) == 0
    rows = read_results(tmp_path / "results_world.jsonl")
    assert sorted(r.episode_id for r in rows) == ["flat-e000-k3", "flat-e001-k3", "office-e000-k3", "office-e001-k3"]
    assert all(r.error is None and r.config_hash for r in rows)
    assert main(args) == 0 and "skipped 4 already done" in capsys.readouterr().out
    # a row that timed out (say, while the machine was paused) is kept, or rerun with --retry-failed
    path = tmp_path / "results_world.jsonl"
    lines = path.read_text().splitlines()
    timed_out = {**json.loads(lines[0]), "success": False, "error": "EpisodeTimeoutError: episode exceeded its timeout"}
    path.write_text("\n".join([json.dumps(timed_out), *lines[1:]]) + "\n")
    assert main(args) == 0 and "skipped 4 already done" in capsys.readouterr().out
    assert main([*args, "--retry-failed"]) == 0 and "skipped 3 already done" in capsys.readouterr().out
    latest = latest_rows(read_results(path))
    assert len(latest) == 4 and all(r.error is None for r in latest)


def test_bench_refuses_a_world_file_edited_since_its_rows(worlds_dir: Path, tmp_path: Path) -> None:
    folder = tmp_path / "w"
    folder.mkdir()
    (folder / "flat.json").write_text((worlds_dir / "flat.json").read_text())
    args = ["bench", "--world", str(folder), "--methods", "oracle", "--episodes", "1", *FAST, "--out",
            str(tmp_path / "out")]
    assert main(args) == 0
    data = json.loads((folder / "flat.json").read_text())
    data["objects"] = data["objects"][:-1]  # the user moves furniture out
    (folder / "flat.json").write_text(json.dumps(data))
    assert main(args) == 2  # its stored row is of another world: refused, not resumed


@pytest.mark.parametrize("content, message", [
    ("{", "malformed JSON"),
    ('{"format": "finder-world", "version": 1, "rooms": []}', "metadata"),
])
def test_a_bad_world_file_stops_every_command_before_anything_runs(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], content: str, message: str
) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text(content)
    out = tmp_path / "out"
    for command in (["demo", "--world", str(bad), "--out", str(out)],
                    ["bench", "--world", str(bad), "--out", str(out)],
                    ["rehearse", "--world", str(bad), "--out", str(out)]):
        assert main(command) == 2
        err = capsys.readouterr().err
        assert err.startswith("finder: error:") and message in err and "Traceback" not in err
    assert not out.exists()


def test_a_world_that_cannot_hold_three_targets_is_refused_up_front(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    data = world_to_dict(generate_world(3))
    data["objects"] = [o for o in data["objects"] if o["category"] in ("sofa", "bed") and o["support"] is None]
    path = tmp_path / "bare.json"
    path.write_text(json.dumps(data))
    assert main(["bench", "--world", str(path), "--methods", "oracle", *FAST, "--out", str(tmp_path / "o")]) == 2
    assert "has only" in capsys.readouterr().err and not (tmp_path / "o").exists()


@pytest.mark.slow
def test_demo_and_rehearse_run_in_a_world_file(worlds_dir: Path, tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    office = str(worlds_dir / "office.json")
    assert main(["demo", "--world", office, "--steps", "3", "--out", str(tmp_path / "demo")]) == 0
    assert (tmp_path / "demo" / "demo.png").is_file()
    assert main(["rehearse", "--world", office, "--trials", "1", "--steps", "3", "--workers", "1",
                 "--out", str(tmp_path / "rehearse")]) == 0
    trials = (tmp_path / "rehearse" / "trials.md").read_text()
    assert "office-k3-s000" in trials and "lab-" not in trials
    assert main(["demo", "--world", office, "--world-seed", "3", "--out", str(tmp_path / "x")]) == 2
    assert "not both" in capsys.readouterr().err


def test_gym_env_resets_into_a_world_file(worlds_dir: Path) -> None:
    from tests.twin.gym.helpers import small_env

    env = small_env(budget_steps=2)
    try:
        _, info = env.reset(seed=0, options={"world_file": str(worlds_dir / "flat.json")})
        assert info["world"] == "flat"
        with pytest.raises(WorldFileError):
            env.reset(options={"world_file": str(worlds_dir / "missing.json")})
        _, info = env.reset(seed=0, options={"world_file": None})
        assert info["world"] == "w1"
    finally:
        env.close()


@pytest.mark.slow
def test_finder_searches_the_flat_imported_from_its_ros_map(tmp_path: Path) -> None:
    """The shipped hand-drawn map, imported and furnished, then a Finder episode in it: the README's path from a
    robot's map to a rehearsal in that building."""
    from worlds.io import load_world

    house = tmp_path / "flat.json"
    ros_map = Path(__file__).resolve().parents[3] / "worlds" / "maps" / "flat.yaml"
    assert main(["world", "--from-ros-map", str(ros_map), "--furnish", "semantic", "--out", str(house)]) == 0
    assert len(load_world(house).rooms) == 5
    assert main(["bench", "--world", str(house), "--methods", "finder", "--episodes", "1", "--steps", "100",
                 "--kinect", "80x60", "--workers", "1", "--out", str(tmp_path / "out")]) == 0
    (row,) = read_results(tmp_path / "out" / "results_world.jsonl")
    assert row.episode_id == "flat-e000-k3" and row.error is None and row.decision_steps > 0
    assert row.path_length_m > 0.5  # it drove through the imported building


@pytest.mark.slow
def test_an_episode_dataset_naming_world_files_is_a_benchmark(worlds_dir: Path, tmp_path: Path,
                                                              capsys: pytest.CaptureFixture[str]) -> None:
    from twin.trials.dataset import load_dataset

    dataset = tmp_path / "sets" / "mine.json"
    assert main(["dataset", "--make", "mine", "--world", str(worlds_dir), "--episodes", "2", "--out",
                 str(dataset)]) == 0
    loaded = load_dataset(dataset)
    named = [Path(e.world_file or "").name for e in loaded.splits["test"]]
    assert named == ["flat.json", "flat.json", "office.json", "office.json"]  # relative to the dataset's folder
    assert main(["dataset", "--show", str(dataset)]) == 0 and "2 world files" in capsys.readouterr().out
    out = tmp_path / "out"
    assert main(["bench", "--dataset", str(dataset), "--split", "test", "--episodes", "4", "--methods", "oracle",
                 *FAST, "--out", str(out)]) == 0
    rows = read_results(out / "results_semantic.jsonl")
    assert sorted(r.episode_id for r in rows) == ["flat-e000-k3", "flat-e001-k3", "office-e000-k3", "office-e001-k3"]
    moved = json.loads(dataset.read_text())
    moved["splits"]["test"][0]["world_file"] = "nowhere.json"
    dataset.write_text(json.dumps(moved))
    assert main(["bench", "--dataset", str(dataset), "--split", "test", "--episodes", "1", "--methods", "oracle",
                 *FAST, "--out", str(tmp_path / "o2")]) == 2
    assert "cannot read world file" in capsys.readouterr().err
