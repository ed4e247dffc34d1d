"""Mutated world files: the loader returns a valid World or raises WorldFileError, never anything else;
an accepted world holds only finite numbers and its ground-truth grid is built or refused cleanly."""

from __future__ import annotations

import contextlib
import functools
import json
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
from worlds.generator import generate_world
from worlds.io import world_from_dict, world_from_json, world_to_dict
from worlds.model import World
from worlds.occupancy import ground_truth_grid
from worlds.validation import WorldFileError

GRID_SAMPLE = 16  # one accepted world in 16 also gets its ground-truth grid (5 ms each)


@functools.cache
def base() -> tuple[dict[str, Any], list[Path], bytes]:
    """A small generated house (3 rooms, 10 walls, 2 doors) with 10 of its objects, its paths and its text."""
    doc = json.loads(json.dumps(world_to_dict(generate_world(1))))
    kept = [o for o in doc["objects"] if o["support"] is None][:8]
    ids = {o["id"] for o in kept}
    doc["objects"] = kept + [o for o in doc["objects"] if o["support"] in ids][:2]
    world_from_dict(doc)  # still valid
    return doc, all_paths(doc), json.dumps(doc).encode("utf-8")


def check_accepted(world: World, grid: bool) -> None:
    json.dumps(world_to_dict(world), allow_nan=False)  # raises ValueError on a NaN or an infinity
    if grid:
        with contextlib.suppress(WorldFileError, ConfigError):
            ground_truth_grid(world)


def load(load_fn: Any, source: Any, code: int, paths: list[Path]) -> World | None:
    """``load_fn(source)``, None for a WorldFileError (one line), an AssertionError naming the case otherwise."""
    return load_or_refused(load_fn, source, WorldFileError, code, paths, _one_line)


def _one_line(message: str) -> None:
    assert message and "\n" not in message, message


@pytest.mark.slow
@fuzz_settings(0.6)
@given(case_codes)
def test_mutated_world_documents_load_or_name_the_field(code: int) -> None:
    doc, paths, _ = base()
    case = decode_case(code)
    world = load(world_from_dict, mutate(doc, paths, case.mutations), code, paths)
    if world is not None:
        check_accepted(world, case.choice % GRID_SAMPLE == 0)


@pytest.mark.slow
@fuzz_settings(0.4)
@given(case_codes)
def test_mangled_world_files_load_or_name_the_fault(code: int) -> None:
    doc, paths, text = base()
    case = decode_case(code)
    if case.choice & 1:  # a mutated document, as Python's json writes it (NaN, Infinity, 1e400, ...)
        text = json.dumps(mutate(doc, paths, case.mutations[:2])).encode("utf-8")
    if case.text_fault is not None:
        text = mangle(text, case.text_fault)
    world = load(world_from_json, text, code, paths)
    if world is not None:
        check_accepted(world, (case.choice >> 1) % GRID_SAMPLE == 0)
