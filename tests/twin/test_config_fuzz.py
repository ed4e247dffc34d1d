"""Mutated YAML configs: the loader returns a valid EpisodeConfig or raises ConfigError naming the field
(or the place in the file), never anything else."""

from __future__ import annotations

import dataclasses
import functools
import pathlib
from typing import Any

import pytest
import yaml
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
from twin.config_files import config_from_yaml, dump_config, from_mapping, load_config
from twin.episode.config import EpisodeConfig

# Values only YAML text can hold: its own spellings of infinities, NaN, huge and odd numbers, timestamps, tags,
# anchors and aliases, flow collections.
YAML_TOKENS = (
    ".nan", ".inf", "-.inf", ".NaN", "1" + "0" * 400, "1.0e+400", "-1.0e+400", "0x7fffffffffffffffff", "0o777",
    "0b101", "1_000", "1:30", "2001-12-14", "2001-13-45", "2001-12-14t21:59:43.10-05:00", "~", "null", "yes",
    "off", "''", "'\\x00'", '"\\u0000"', "[1, [2, {a: b}]]", "{a: 1}", "[]", "{}", "&a [*a]", "*undefined",
    "!!binary aGVsbG8=", "!!python/object:os.system x", "!!int x", "!!float x", "!!bool x", "!!timestamp x",
    "!!set {a, b}", "!!omap [a: 1]", "|\n  block", ">-\n  folded", "- a\n- b", "? complex\n: key", "\t",
    "%YAML 1.1", "---", "...", "@", "`", "#comment", "'unterminated", '"unterminated', "[unterminated",
)


@functools.cache
def base() -> tuple[dict[str, Any], list[Path], bytes]:
    """The `finder config` template as parsed, its paths, and the text of a file a user might write: the
    template's world, task, evaluation and a few robot and method sections (100 lines, parsed in about 1 ms;
    the whole template takes 3 ms)."""
    template = dump_config(EpisodeConfig())
    doc = yaml.safe_load(template)
    assert from_mapping(EpisodeConfig, doc, "") == EpisodeConfig()
    robot, method = doc["robot"], doc["method"]
    part = {"world": doc["world"], "task": doc["task"],
            "robot": {"sim": robot["sim"], "turtlebot": {"kinect": robot["turtlebot"]["kinect"]}},
            "method": {"name": method["name"], "agent": {"decision_hz": method["agent"]["decision_hz"]},
                       "navigator": {"recovery": method["navigator"]["recovery"]}},
            "evaluation": doc["evaluation"]}
    text = yaml.safe_dump(part, sort_keys=False)
    config_from_yaml(text, EpisodeConfig)  # valid
    return doc, all_paths(doc), text.encode("utf-8")


def load(load_fn: Any, source: Any, code: int, paths: list[Path]) -> EpisodeConfig | None:
    config = load_or_refused(load_fn, source, ConfigError, code, paths, _not_empty)
    assert config is None or isinstance(config, EpisodeConfig)
    return config


def _not_empty(message: str) -> None:
    assert message, "an empty message"


def with_token(text: bytes, choice: int) -> bytes:
    """``text`` with the value of one line replaced by a YAML token (``choice`` picks both)."""
    lines = text.split(b"\n")
    k = choice % len(lines)
    line = lines[k]
    head = line[: line.index(b": ") + 2] if b": " in line else line[: line.index(b"- ") + 2] if b"- " in line else b""
    lines[k] = head + YAML_TOKENS[(choice // len(lines)) % len(YAML_TOKENS)].encode("utf-8")
    return b"\n".join(lines)


@pytest.mark.slow
@fuzz_settings(0.6)
@given(case_codes)
def test_mutated_configs_load_or_name_the_field(code: int) -> None:
    doc, paths, _ = base()
    load(lambda d: from_mapping(EpisodeConfig, d, ""), mutate(doc, paths, decode_case(code).mutations), code, paths)


@pytest.mark.slow
@fuzz_settings(0.4)
@given(case_codes)
def test_mangled_config_files_load_or_name_the_fault(code: int) -> None:
    _, paths, text = base()
    case = decode_case(code)
    if case.choice & 1:
        text = with_token(text, case.choice >> 1)
    if case.text_fault is not None and (case.choice & 2 or not case.choice & 1):
        text = mangle(text, case.text_fault)
    load(lambda t: config_from_yaml(t, EpisodeConfig), text, code, paths)


# Nine levels of nine aliases: 393 bytes that stand for 9^9 strings. The old loader hung quoting the value
# it refused ("task.seed must be a int, got [[[...") by repr() over the whole tree.
BILLION_LAUGHS = "task: {seed: [&a [lol, lol, lol, lol, lol, lol, lol, lol, lol], " + ", ".join(
    f"&{n} [{', '.join(['*' + p] * 9)}]" for p, n in zip("abcdefgh", "bcdefghi", strict=True)
) + "]}\n"


@pytest.mark.parametrize(
    ("text", "match"),
    [
        (BILLION_LAUGHS, "holds more than 100000 values"),
        ("&a [*a]\n", "holds more than 100000 values"),  # a list holding itself
        ("task: {seed: &s [*s]}\n", "holds more than 100000 values"),
        ("task: {n_targets: .nan}\n", "task.n_targets must be an int"),
        ("robot: {sim: {physics_hz: .nan}}\n", "robot.sim.physics_hz must be a finite number, got nan"),
        ("robot: {sim: {physics_hz: -.inf}}\n", "robot.sim.physics_hz must be a finite number"),
        ("robot: {sim: {physics_hz: 1.0e+400}}\n", "robot.sim.physics_hz must be a finite number, got inf"),
        ("robot: {sim: {physics_hz: 1" + "0" * 400 + "}}\n", "physics_hz must be a finite number, got an integer"),
        ("task: {n_targets: 1" + "0" * 5000 + "}\n", "is not valid YAML: ValueError"),
        ("task: {n_targets: 1" + "0" * 30 + "}\n", "task.n_targets must be an int .of at most 64 bits"),
        ("task: {n_targets: true}\n", "task.n_targets must be an int"),
        ("task: {seed: 2001-13-45}\n", "is not valid YAML: ValueError"),
        ("task: {seed: !!bool maybe}\n", "is not valid YAML: KeyError"),
        ("task: {seed: !!python/object:os.system x}\n", "is not valid YAML"),
        ("world: {generator: {floor_plan: {door_width_m: [0.8]}}}\n", r"door_width_m must be a list of 2 values"),
        ("world: {generator: {floor_plan: {door_width_m: [a, 1.0]}}}\n", r"door_width_m\[0\] must be a finite number"),
        ("world: {generator: {layout: true}}\n", "world.generator.layout must be one of"),
        ("task: {targets: [[tv]]}\n", r"task.targets\[0\] must be a str"),
        ("task: [1, 2]\n", "task must be a mapping of TaskConfig fields"),
        ("42\n", "the config must be a mapping"),
        ("method: {name: teleport}\n", "method: unknown method 'teleport'"),
        ("{1: 2}\n", "unknown config key '1'"),
    ],
)
def test_yaml_that_used_to_crash_or_slip_through(text: str, match: str) -> None:
    with pytest.raises(ConfigError, match=match):
        config_from_yaml(text, EpisodeConfig)


def test_files_that_are_not_configs(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "c.yaml"
    cases = ((b"\xff\xfetask: {}", "not UTF-8"), (b"task: {seed: 1}\x00\x01", "not valid YAML"),
             (b"[" * 100_000, "not valid YAML"), (b"task:\n  seed: 3\n  n_tar", "not valid YAML"),
             (b"task:\n  seed: 3\n  n_tar: 1", "unknown config key 'task.n_tar'"))
    for raw, match in cases:
        path.write_bytes(raw)
        with pytest.raises(ConfigError, match=match):
            load_config(path, EpisodeConfig)
    with path.open("wb") as f:
        f.truncate(2 * 1024 * 1024)
    with pytest.raises(ConfigError, match="more than the 1048576 a config file may hold"):
        load_config(path, EpisodeConfig)


def test_a_check_that_meets_odd_values_becomes_a_config_error() -> None:
    @dataclasses.dataclass(frozen=True)
    class Odd:
        rate_hz: float = 1.0

        def __post_init__(self) -> None:
            _ = 1 / (self.rate_hz - 1.0)  # ZeroDivisionError at 1.0

    with pytest.raises(ConfigError, match="odd: float division by zero"):
        from_mapping(Odd, {"rate_hz": 1.0}, "odd")
