"""SPL/MSPL, progress, PPL, the results row and aggregation."""

from __future__ import annotations

import json
import math

import pytest

from twin.evaluation.metrics import aggregate, ppl, progress, spl
from twin.evaluation.row import EpisodeRow


def row(episode: str, method: str, success: bool, mspl: float = 0.5, steps: int = 10) -> EpisodeRow:
    return EpisodeRow(
        episode_id=episode, method=method, success=success, progress=1.0 if success else 0.0,
        mspl=mspl if success else 0.0, ppl=0.0, path_length_m=12.0, optimal_length_m=6.0, decision_steps=steps,
        sim_time_s=30.0, wall_time_s=1.0, error=None, num_targets=3,
    )


def test_spl_hand_values() -> None:
    assert spl(True, 5.0, 10.0) == pytest.approx(0.5)
    assert spl(True, 5.0, 4.0) == pytest.approx(1.0)  # a path shorter than l (discretisation) is capped at 1
    assert spl(False, 5.0, 5.0) == 0.0
    assert spl(False, math.inf, 5.0) == 0.0
    assert spl(True, 0.0, 0.0) == 1.0
    with pytest.raises(ValueError):
        spl(True, math.inf, 3.0)


def test_progress_and_ppl() -> None:
    assert progress(2, 3) == pytest.approx(2 / 3)
    assert ppl(2, 3, 4.0, 8.0) == pytest.approx(2 / 3 * 0.5)
    assert ppl(0, 3, 0.0, 8.0) == 0.0
    with pytest.raises(ValueError):
        progress(4, 3)


def test_row_json_round_trip_with_non_finite_values() -> None:
    crashed = EpisodeRow.crashed("e1", "finder", "RuntimeError: boom", wall_time_s=2.5, num_targets=3)
    text = json.dumps(crashed.to_json_dict(), allow_nan=False)
    back = EpisodeRow.from_json_dict(json.loads(text))
    assert back.error == "RuntimeError: boom" and back.failed and not back.success
    assert math.isnan(back.path_length_m)
    ok = row("e2", "vlfm", True)
    assert EpisodeRow.from_json_dict(json.loads(json.dumps(ok.to_json_dict()))) == ok
    with pytest.raises(ValueError, match="unknown"):
        EpisodeRow.from_json_dict({**ok.to_json_dict(), "bogus": 1})


def test_aggregate_means_and_success_only_steps() -> None:
    rows = [row("a", "finder", True, 0.8, 20), row("b", "finder", False, steps=500),
            EpisodeRow.crashed("c", "finder", "boom"), row("a", "vlfm", True, 0.4, 40)]
    summary = aggregate(rows)
    finder = summary["finder"]
    assert finder.episodes == 3 and finder.errors == 1
    assert finder.sr == pytest.approx(1 / 3)
    assert finder.mspl == pytest.approx(0.8 / 3)
    assert finder.mean_decision_steps_success == pytest.approx(20.0)
    assert summary["vlfm"].sr == 1.0
    with pytest.raises(ValueError, match="duplicate"):
        aggregate([row("a", "x", True), row("a", "x", False)])
