"""Point-goal navigation in the twin, CI-sized: the benchmark's trials (benchmarks/bench_pointnav.py
runs 40) on the map built online from the Kinect, with the twin's navigation profile."""

from __future__ import annotations

import pytest

from twin.episode.pointnav import pick_start_goal, run_trial

pytestmark = [pytest.mark.sim, pytest.mark.slow]


@pytest.mark.parametrize("seed", [0, 5])
def test_room_to_room_through_doors_without_touching_anything(seed: int) -> None:
    trial = run_trial(seed)
    assert trial is not None
    assert trial.success, trial
    assert trial.contacts == 0
    assert 8.0 <= trial.geodesic_m <= 15.0
    assert trial.path_m < 1.5 * trial.geodesic_m


def test_same_seed_same_trial() -> None:
    a, b = pick_start_goal(3), pick_start_goal(3)
    assert a is not None and b is not None
    assert (a[1], a[2], a[3]) == (b[1], b[2], b[3])
    first, again = run_trial(3, time_limit_s=20.0), run_trial(3, time_limit_s=20.0)
    assert first is not None and again is not None
    assert (first.path_m, first.contacts, first.sim_s) == (again.path_m, again.contacts, again.sim_s)
