"""Suite-wide hooks: a run that deselects tests by marker (``make quick``) ends by saying what it left out."""

from __future__ import annotations

from collections import Counter

import pytest

DESELECTED = pytest.StashKey[Counter[str]]()
MARKS = {"slow", "sim"}


def pytest_configure(config: pytest.Config) -> None:
    config.stash[DESELECTED] = Counter()


def pytest_deselected(items: list[pytest.Item]) -> None:
    for item in items:
        marks = sorted({m.name for m in item.iter_markers()} & MARKS) or ["unmarked"]
        item.config.stash[DESELECTED]["+".join(marks)] += 1


def pytest_terminal_summary(terminalreporter: pytest.TerminalReporter, config: pytest.Config) -> None:
    counts = config.stash[DESELECTED]
    if counts:
        by_mark = ", ".join(f"{n} {mark}" for mark, n in sorted(counts.items()))
        terminalreporter.write_line(f"left out: {counts.total()} tests ({by_mark}); `make test` runs them all")
