"""Mutated results files: the reader returns rows or raises ResultsFileError naming the line, never anything
else; an accepted file's rows write back to the same rows; damage in the last line only is tolerated."""

from __future__ import annotations

import functools
import json
from typing import Any

import pytest
from hypothesis import given

from finder.types import StopReason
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
from tests.twin.trials.tasks import demo_run_fn
from twin.evaluation.row import EpisodeRow
from twin.trials.errors import ResultsFileError
from twin.trials.execution import TrialTask
from twin.trials.results_io import parse_results


@functools.cache
def base() -> tuple[list[dict[str, Any]], list[Path], bytes]:
    """Three rows as a results file holds them: a success, a failed episode, a crashed one."""
    rows = [demo_run_fn(TrialTask(f"w{i}-e000-k3", "finder", seed=i, num_targets=3)) for i in range(2)]
    rows[0] = EpisodeRow(**{**rows[0].__dict__, "targets": ("tv", "sofa", "bed"), "found": ("tv",),
                            "false_claims": ("bed",), "stop_reason": StopReason.BUDGET, "world_seed": 0, "seed": 0,
                            "contacts": 2, "contact_s": 0.4, "config_hash": "ab12", "code_version": "0.1.0"})
    rows.append(EpisodeRow.crashed("w2-e000-k3", "finder", "RuntimeError: boom", wall_time_s=1.0, num_targets=3))
    docs = [r.to_json_dict() for r in rows]
    return docs, all_paths(docs), b"".join(json.dumps(d).encode() + b"\n" for d in docs)


def read(data: bytes, code: int, paths: list[Path]) -> list[EpisodeRow] | None:
    return load_or_refused(parse_results, data, ResultsFileError, code, paths, _names_the_line)


def _names_the_line(message: str) -> None:
    assert "line " in message and "\n" not in message, message


def check_accepted(rows: list[EpisodeRow]) -> None:
    for row in rows:
        again = EpisodeRow.from_json_dict(json.loads(json.dumps(row.to_json_dict(), allow_nan=False)))
        assert again.to_json_dict() == row.to_json_dict()


@pytest.mark.slow
@fuzz_settings(0.6)
@given(case_codes)
def test_mutated_rows_read_or_name_the_line(code: int) -> None:
    docs, paths, _ = base()
    case = decode_case(code)
    mutated = mutate(docs, paths, case.mutations)
    try:
        text = b"".join(json.dumps(d).encode() + b"\n" for d in mutated) if isinstance(mutated, list) else b""
    except (ValueError, TypeError, RecursionError):
        return  # not serialisable as JSON (a value that refers to itself): no file can hold it
    rows = read(text, code, paths)
    if rows is not None:
        check_accepted(rows)


@pytest.mark.slow
@fuzz_settings(0.4)
@given(case_codes)
def test_mangled_results_files_read_or_name_the_line(code: int) -> None:
    _, paths, text = base()
    case = decode_case(code)
    if case.text_fault is not None:
        text = mangle(text, case.text_fault)
    rows = read(text, code, paths)
    if rows is not None:
        check_accepted(rows)


def test_a_torn_last_line_is_dropped_and_damage_before_it_is_named() -> None:
    _, _, text = base()
    assert len(parse_results(text[:-20])) == 2  # the last row cut short: the two before it
    lines = text.split(b"\n")
    lines[1] = lines[1][:30]
    try:
        parse_results(b"\n".join(lines))
    except ResultsFileError as error:
        assert "line 2" in str(error)
    else:
        raise AssertionError("a damaged middle line was accepted")
