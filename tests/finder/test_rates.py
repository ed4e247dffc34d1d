"""Nested loop rates: whole tick counts, and the rest refused."""

from __future__ import annotations

from finder.rates import ticks_per


def test_whole_tick_counts() -> None:
    assert ticks_per(240.0, 10.0) == 24  # physics steps per control tick
    assert ticks_per(1.0 / 0.1, 2.5) == 4  # control ticks per decision, from a period in floating point
    assert ticks_per(10.0, 10.0) == 1


def test_a_rate_that_does_not_nest_is_refused() -> None:
    assert ticks_per(10.0, 3.0) is None  # 3.33 ticks
    assert ticks_per(10.0, 20.0) is None  # the slow loop faster than the fast one
    assert ticks_per(10.0, 10.0 / 1.001) is None  # 1.001 ticks: within no tolerance that matters
