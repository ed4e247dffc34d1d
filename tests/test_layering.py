"""DESIGN.md rule 1: the method never imports the simulator."""

import importlib
import pkgutil
import subprocess
import sys

import finder


def test_importing_every_finder_module_leaves_pybullet_out() -> None:
    names = [m.name for m in pkgutil.walk_packages(finder.__path__, prefix="finder.")]
    assert "finder.types" in names and "finder.robot" in names
    code = (
        "import importlib, sys\n"
        f"for name in {names!r}:\n"
        "    importlib.import_module(name)\n"
        "assert 'pybullet' not in sys.modules, 'a finder module imported pybullet'\n"
        "assert not any(m.startswith('twin') for m in sys.modules), 'a finder module imported twin'\n"
    )
    # A fresh interpreter: this test process may already have pybullet loaded by other tests.
    subprocess.run([sys.executable, "-c", code], check=True)


def test_finder_modules_import_in_process() -> None:
    for m in pkgutil.walk_packages(finder.__path__, prefix="finder."):
        importlib.import_module(m.name)
