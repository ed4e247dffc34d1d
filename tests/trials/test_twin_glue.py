"""The trials package stays pybullet-free at import; the twin's episode result maps onto a results row."""

from __future__ import annotations

import importlib
import math
import pkgutil
import subprocess
import sys
from dataclasses import dataclass

import twin.trials
from twin.trials.twin_tasks import metrics_from_result


def test_importing_every_trials_module_does_not_import_pybullet() -> None:
    names = [f"twin.trials.{m.name}" for m in pkgutil.iter_modules(twin.trials.__path__)]
    code = "import sys\n" + "".join(f"import {n}\n" for n in names) + "print('pybullet' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
    for name in names:
        importlib.import_module(name)


@dataclass(frozen=True)
class FakeResult:
    targets: tuple[str, ...] = ("tv", "bed", "sofa")
    success: bool = False
    progress: float = 2 / 3
    path_length_m: float = 20.0
    optimal_length_m: float | None = None
    mspl: float | None = None
    ppl: float | None = 0.3
    decision_steps: int = 120
    sim_time_s: float = 60.0
    wall_time_s: float = 9.0


def test_metrics_from_result_maps_fields_and_missing_values() -> None:
    row = metrics_from_result(FakeResult(), "w0-e000-k3", "unified")
    assert row.key == ("w0-e000-k3", "unified") and row.num_targets == 3 and row.decision_steps == 120
    assert row.mspl == 0.0 and math.isnan(row.optimal_length_m) and row.ppl == 0.3 and row.error is None
    unknown_l = metrics_from_result(FakeResult(success=True, progress=1.0, ppl=None), "e", "unified")
    assert math.isnan(unknown_l.mspl) and math.isnan(unknown_l.ppl)
