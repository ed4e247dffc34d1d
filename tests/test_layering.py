"""DESIGN.md rules 1 and 8: the method never imports the simulator or the twin; worlds are data, built without
pybullet; the evaluator and the batch runner import no simulator either."""

from __future__ import annotations

import importlib
import pkgutil
import subprocess
import sys
from types import ModuleType

import pytest

import finder
import twin.evaluation
import twin.trials
import worlds


def _modules(package: ModuleType) -> list[str]:
    return [m.name for m in pkgutil.walk_packages(package.__path__, prefix=f"{package.__name__}.")]


def _imports_in_a_fresh_interpreter(names: list[str]) -> set[str]:
    """The top-level packages loaded after importing ``names`` in a fresh interpreter (this test process may
    already hold pybullet, loaded by other tests)."""
    code = (
        "import importlib, sys\n"
        f"for name in {names!r}:\n"
        "    importlib.import_module(name)\n"
        "print(' '.join(sorted({m.split('.')[0] for m in sys.modules})))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)
    return set(out.stdout.split())


def test_finder_imports_neither_pybullet_nor_the_twin() -> None:
    names = _modules(finder)
    assert {"finder.types", "finder.robot", "finder.agent.search", "finder.methods"} <= set(names)
    loaded = _imports_in_a_fresh_interpreter(names)
    assert "finder" in loaded
    assert "pybullet" not in loaded and "twin" not in loaded


@pytest.mark.slow
def test_worlds_import_neither_pybullet_nor_the_twin() -> None:
    names = _modules(worlds)
    assert {"worlds.model", "worlds.generator", "worlds.io"} <= set(names)
    loaded = _imports_in_a_fresh_interpreter(names)
    assert "worlds" in loaded
    assert "pybullet" not in loaded and "twin" not in loaded


@pytest.mark.slow
def test_evaluation_and_trials_import_no_simulator() -> None:
    names = _modules(twin.evaluation) + _modules(twin.trials)
    assert {"twin.evaluation.route", "twin.evaluation.row", "twin.trials.runner"} <= set(names)
    loaded = _imports_in_a_fresh_interpreter(names)
    assert "twin" in loaded and "pybullet" not in loaded


def test_every_module_imports_in_process() -> None:
    for name in _modules(finder) + _modules(worlds) + _modules(twin.evaluation) + _modules(twin.trials):
        importlib.import_module(name)
