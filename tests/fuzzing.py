"""Mutations of valid input files for the loaders' property tests (``tests/**/test_*_fuzz.py``).

A case starts from a valid document (parsed once) and applies one to three mutations: drop a key or a
list item, put a value of another kind in its place (None, bools, huge integers, NaN, infinities,
1e308, empty and long strings, nested garbage), duplicate a list item, scale or nudge a number, add
an unknown key. Containers are copied only along the mutated path, so a case costs microseconds
before the loader runs. Text mutations truncate the serialised file, or flip, insert or delete bytes.

A case is one integer drawn by Hypothesis (``st.integers(0, CASE_CODES)``) that :func:`decode_case`
unpacks into the mutations: one draw per case keeps Hypothesis' own cost near 0.4 ms, and a smaller
code is a simpler case (fewer mutations, nearer the document's start, plainer values), so shrinking
a failure still means something. ``describe`` prints what a code does.

``FINDER_FUZZ_EXAMPLES`` (default 10000) is the number of cases per file kind, shared among that
kind's tests by ``share``; CI runs the default with a fixed seed (``derandomize``); a local run may
ask for more: ``FINDER_FUZZ_EXAMPLES=100000 pytest tests -k fuzz``.
"""

from __future__ import annotations

import functools
import math
import os
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

FUZZ_EXAMPLES = int(os.environ.get("FINDER_FUZZ_EXAMPLES", "10000"))
CASE_BITS = 128
case_codes = st.integers(0, 2**CASE_BITS - 1)

Path = tuple[Any, ...]


def fuzz_settings(share: float) -> settings:
    """Settings of a test that runs ``share`` of its file kind's cases, with a fixed seed."""
    return settings(max_examples=max(1, round(FUZZ_EXAMPLES * share)), derandomize=True, deadline=None,
                    database=None, suppress_health_check=list(HealthCheck), print_blob=False)


LONG = "x" * 5000
_LAUGHS: Any = ["lol"]
for _ in range(12):  # what a YAML alias bomb parses to: a small graph that is a huge tree (4096 leaves)
    _LAUGHS = [_LAUGHS, _LAUGHS]
GARBAGE: tuple[Any, ...] = (
    None, True, False, 0, 1, -1, 2, 3, 7, 100, 2**31, 2**63, 2**64, 10**30, 10**400, -(10**400), 0.5, -0.0,
    1e-300, 5e-324, 1e-7, 0.001, 0.01, 1e6, 1e15, 1e308, -1e308, -1.0, 999.0, 1001.0, 350.5, 50.5, 20.5,
    math.nan, math.inf, -math.inf, "", " ", "0", "1.5", "nan", "null", "true", "NaN", LONG, "\x00",
    "\u00fc\u6f22", "\ud800", "chair", "sofa", "kitchen", "wall_0", "val", "test", "semantic", [], [1],
    [1, 2], [1, 2, 3], [0.0, 0.0], [[1, 2], [3, 4]], [None] * 40, ["a", "b"], [[0, 0], [1, 0], [1, 1]],
    {}, {"a": 1}, {"": None}, {"x_m": 1.0, "y_m": 2.0, "yaw_rad": 0.0}, [[[[[[]]]]]], _LAUGHS,
    {"nested": {"deeper": [{"x": math.nan}]}},
)
FACTORS = (1e6, -1e6, 1e300, -1.0, 0.0, 1e-6, 10.0, 0.5, 2.0, 1e-300, 1.001, 100.0)
OPS = ("drop", "set", "set", "dup", "scale", "nudge", "nudge", "extra")


@dataclass(frozen=True)
class Mutation:
    path_code: int  # the path is paths[path_code % len(paths)]
    op: str
    value_code: int  # picks the value, factor or nudge

    def value(self) -> Any:
        return GARBAGE[self.value_code % len(GARBAGE)]

    def factor(self) -> float:
        return FACTORS[self.value_code % len(FACTORS)]

    def nudge_m(self) -> float:
        return (self.value_code - 512) / 128  # [-4, 4) m in steps of 1/128


@dataclass(frozen=True)
class TextFault:
    kind: str  # "truncate" | "flip" | "insert" | "delete"
    at: float  # where, as a fraction of the text
    count: int  # 1-4 bytes
    byte: int


@dataclass(frozen=True)
class Case:
    mutations: tuple[Mutation, ...]
    text_fault: TextFault | None  # used by the tests that feed text
    choice: int  # spare bits for the test's own choices (e.g. whether to build the grid)


def decode_case(code: int) -> Case:
    """The mutations a case code stands for (see the module docstring)."""
    choice, code = code & 0xFFFF, code >> 16
    n, code = code % 3 + 1, code // 3
    mutations = []
    for _ in range(n):
        mutations.append(Mutation(code & 0xFFFF, OPS[(code >> 16) & 7], (code >> 19) & 0x3FF))
        code >>= 29
    fault = None
    if code & 3:  # three cases in four mangle the text
        kind = ("truncate", "flip", "insert", "delete")[(code >> 2) & 3]
        fault = TextFault(kind, ((code >> 4) & 0xFFFFF) / 2**20, ((code >> 24) & 3) + 1, (code >> 26) & 0xFF)
    return Case(tuple(mutations), fault, choice)


def all_paths(doc: Any, path: Path = ()) -> list[Path]:
    """Every path to a node of ``doc`` (dict keys and list indices), the root included."""
    out = [path]
    if isinstance(doc, dict):
        for key, value in doc.items():
            out.extend(all_paths(value, (*path, key)))
    elif isinstance(doc, list):
        for i, value in enumerate(doc):
            out.extend(all_paths(value, (*path, i)))
    return out


_DROP = object()


def replace_at(doc: Any, path: Path, change: Callable[[Any], Any]) -> Any:
    """``doc`` with the node at ``path`` replaced by ``change(node)`` (``_DROP`` deletes it); the containers
    on the path are copied, the rest shared. A path an earlier mutation removed leaves ``doc`` as it is."""
    if not path:
        return change(doc)
    key, rest = path[0], path[1:]
    if isinstance(doc, dict) and key in doc:
        copy: Any = dict(doc)
    elif isinstance(doc, list) and isinstance(key, int) and key < len(doc):
        copy = list(doc)
    else:
        return doc
    new = replace_at(doc[key], rest, change)
    if new is _DROP:
        del copy[key]
    else:
        copy[key] = new
    return copy


def _is_number(node: Any) -> bool:
    return isinstance(node, int | float) and not isinstance(node, bool)


def _scaled(node: Any, factor: float) -> Any:
    if not _is_number(node):
        return node
    try:
        return node * factor
    except OverflowError:
        return math.inf


def _nudged(node: Any, delta: float) -> Any:
    if not _is_number(node):
        return node
    try:
        return node + delta if isinstance(node, float) else node + round(delta)
    except OverflowError:
        return node


def _duplicated(parent: Any, index: Any) -> Any:
    if isinstance(parent, list) and isinstance(index, int) and index < len(parent):
        return [*parent[: index + 1], parent[index], *parent[index + 1 :]]
    return parent


def _change(m: Mutation) -> Callable[[Any], Any]:
    """What mutation ``m`` does to the node at its path (``dup`` works on the parent: see ``mutate``)."""
    value = m.value()
    if m.op == "drop":
        return lambda _node: _DROP
    if m.op == "set":
        return lambda _node: value
    if m.op == "scale":
        return lambda node: _scaled(node, m.factor())
    if m.op == "nudge":
        return lambda node: _nudged(node, m.nudge_m())
    return lambda node: {**node, "zz_unknown": value} if isinstance(node, dict) else node  # extra


def mutate(doc: Any, paths: list[Path], mutations: tuple[Mutation, ...]) -> Any:
    """``doc`` after ``mutations`` (``paths``: ``all_paths(doc)``)."""
    for m in mutations:
        path = paths[m.path_code % len(paths)]
        if m.op in ("drop", "dup") and not path:
            continue
        if m.op == "dup":
            doc = replace_at(doc, path[:-1], functools.partial(_duplicated, index=path[-1]))
        else:
            doc = replace_at(doc, path, _change(m))
    return doc


def mangle(text: bytes, fault: TextFault) -> bytes:
    """``text`` truncated, or with a few bytes flipped, inserted or deleted, as ``fault`` says."""
    at = int(fault.at * len(text))
    if fault.kind == "truncate":
        return text[:at]
    data = bytearray(text)
    for k in range(fault.count):
        pos = min(at + 7 * k, len(data) - 1)
        if fault.kind == "flip" and pos >= 0:
            data[pos] ^= 1 << ((fault.byte + k) & 7)
        elif fault.kind == "insert":
            data[pos:pos] = bytes([(fault.byte * (k + 1)) & 0xFF])
        elif pos >= 0:
            del data[pos]
    return bytes(data)


def describe(code: int, paths: list[Path]) -> str:
    """What case ``code`` does to a document with ``paths``, for a failure message."""
    case = decode_case(code)
    steps = []
    for m in case.mutations:
        detail = {"set": repr(m.value())[:40], "extra": repr(m.value())[:40], "scale": str(m.factor()),
                  "nudge": str(m.nudge_m())}.get(m.op, "")
        steps.append(f"{m.op} {paths[m.path_code % len(paths)]} {detail}".strip())
    return "; ".join(steps) + (f"; then {case.text_fault}" if case.text_fault else "")


def load_or_refused(load_fn: Callable[[Any], Any], source: Any, refusal: type[Exception], code: int,
                    paths: list[Path], check_message: Callable[[str], None] | None = None) -> Any:
    """``load_fn(source)``, or None when it raises ``refusal`` (the loader's own error; ``check_message``
    asserts what its message must be); anything else fails the test with the case that caused it."""
    try:
        return load_fn(source)
    except refusal as error:
        if check_message is not None:
            check_message(str(error))
        return None
    except Exception as error:
        raise AssertionError(f"{type(error).__name__}: {error} after: {describe(code, paths)}") from error
