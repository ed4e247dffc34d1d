"""Mutated episode datasets: the loader returns a valid dataset or raises DatasetFileError naming the field,
never anything else; an accepted dataset holds finite starts and turns into episode configs."""

from __future__ import annotations

import contextlib
import functools
import json
import math
import pathlib
from typing import Any

import pytest
from hypothesis import given

from finder.errors import ConfigError
from tests.fuzzing import (
    Path,
    all_paths,
    case_codes,
    decode_case,
    fuzz_settings,
    load_or_refused,
    mangle,
    mutate,
)
from twin.episode.config import EpisodeConfig
from twin.trials.dataset import (
    SHIPPED_DIR,
    DatasetFileError,
    EpisodeDataset,
    dataset_from_dict,
    dataset_from_json,
    dataset_to_dict,
    load_dataset,
)

CONFIG_SAMPLE = 16  # one accepted dataset in 16 also makes its episode configs (about 1 ms each)


@functools.cache
def base() -> tuple[dict[str, Any], list[Path], bytes]:
    """The shipped semantic dataset cut to three episodes per split, its paths and its text."""
    doc = json.loads((SHIPPED_DIR / "houses-v1-semantic.json").read_text(encoding="utf-8"))
    doc["splits"] = {split: episodes[:3] for split, episodes in doc["splits"].items()}
    dataset_from_dict(doc)  # still valid
    return doc, all_paths(doc), json.dumps(doc).encode("utf-8")


def load(load_fn: Any, source: Any, code: int, paths: list[Path]) -> EpisodeDataset | None:
    return load_or_refused(load_fn, source, DatasetFileError, code, paths, _one_line)


def _one_line(message: str) -> None:
    assert message and "\n" not in message, message


def check_accepted(dataset: EpisodeDataset, configs: bool) -> None:
    assert dataset_from_dict(dataset_to_dict(dataset)) == dataset
    for episodes in dataset.splits.values():
        assert all(math.isfinite(v) for e in episodes for v in (e.start.x_m, e.start.y_m, e.start.yaw_rad))
    if configs:
        for split in dataset.splits:
            with contextlib.suppress(ConfigError):
                dataset.configs(split, EpisodeConfig())


@pytest.mark.slow
@fuzz_settings(0.6)
@given(case_codes)
def test_mutated_datasets_load_or_name_the_field(code: int) -> None:
    doc, paths, _ = base()
    case = decode_case(code)
    dataset = load(dataset_from_dict, mutate(doc, paths, case.mutations), code, paths)
    if dataset is not None:
        check_accepted(dataset, case.choice % CONFIG_SAMPLE == 0)


@pytest.mark.slow
@fuzz_settings(0.4)
@given(case_codes)
def test_mangled_dataset_files_load_or_name_the_fault(code: int) -> None:
    doc, paths, text = base()
    case = decode_case(code)
    if case.choice & 1:
        text = json.dumps(mutate(doc, paths, case.mutations[:2])).encode("utf-8")
    if case.text_fault is not None:
        text = mangle(text, case.text_fault)
    dataset = load(dataset_from_json, text, code, paths)
    if dataset is not None:
        check_accepted(dataset, (case.choice >> 1) % CONFIG_SAMPLE == 0)


def test_files_that_are_not_datasets(tmp_path: pathlib.Path) -> None:
    doc, _, text = base()
    episode = json.dumps(doc["splits"]["val"][0]["start"])
    cases = {
        text.replace(episode.encode(), b"[NaN, 0, 0]", 1): "the JSON literal NaN",
        text.replace(episode.encode(), b"[1e400, 0, 0]", 1): r"splits\.val\[0\]\.start: expected \[x_m, y_m, yaw_rad\]",
        text.replace(episode.encode(), b"[2000.0, 0, 0]", 1): r"splits\.val\[0\]\.start",
        text.replace(b'"task_seed": 0', b'"task_seed": 1' + b"0" * 5000, 1): "an integer of 5001 digits",
        text.replace(b'"task_seed": 0', b'"task_seed": true', 1): r"splits\.val\[0\]\.task_seed",
        b"[" * 100_000: "not JSON",
        b"\xff\xfe": "not UTF-8",
        b"[]": r"\(top\): expected an object",
        text[: len(text) // 2]: "not JSON",
    }
    for raw, match in cases.items():
        path = tmp_path / "d.json"
        path.write_bytes(raw)
        with pytest.raises(DatasetFileError, match=match):
            load_dataset(path)
    with pytest.raises(DatasetFileError, match="no dataset file"):
        load_dataset("bad\x00name")
    with pytest.raises(DatasetFileError, match=r"targets: expected 1-16 distinct category names"):
        dataset_from_dict({**doc, "splits": {"val": [{**doc["splits"]["val"][0], "targets": ["hovercraft"]}]}})
