"""Suite-wide hooks: a run that deselects tests by marker (``make quick``) ends by saying what it left out;
the ``sweep`` tests (minutes of generated cases, ``make sweep``) run only with ``--sweep``."""

from __future__ import annotations

from collections import Counter

import pytest

DESELECTED = pytest.StashKey[Counter[str]]()
MARKS = {"slow", "sim"}


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption("--sweep", action="store_true", help="also run the tests marked sweep (make sweep)")


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """The files that hold a slow test run first, each file's tests together, so that a parallel run hands
    out its long files while the short ones are left to fill in (and does not end on one long file); the
    sweep tests are skipped without ``--sweep``."""
    heavy = {item.path for item in items if item.get_closest_marker("slow")}
    items.sort(key=lambda item: item.path not in heavy)  # stable: the order within each file stays
    if config.getoption("--sweep"):
        return
    skip = pytest.mark.skip(reason="a sweep of minutes: run with --sweep (make sweep)")
    for item in items:
        if "sweep" in item.keywords:
            item.add_marker(skip)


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
