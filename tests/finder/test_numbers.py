"""The one check of input numbers: the cases every reader of input fields relies on."""

from __future__ import annotations

import math

import pytest

from finder.numbers import finite_number, span_text


@pytest.mark.parametrize("value", [True, False, None, "1", [1], math.nan, math.inf, -math.inf, 10**400])
def test_what_is_not_a_finite_number(value: object) -> None:
    assert finite_number(value) is None


def test_ints_and_floats_come_back_as_floats() -> None:
    assert finite_number(3) == 3.0 and isinstance(finite_number(3), float)
    assert finite_number(-2.5) == -2.5


def test_bounds_are_closed_unless_the_lower_one_is_open() -> None:
    assert finite_number(0.0, 0.0, 1.0) == 0.0
    assert finite_number(1.0, 0.0, 1.0) == 1.0
    assert finite_number(0.0, 0.0, 1.0, lo_open=True) is None
    assert finite_number(1.0000001, 0.0, 1.0) is None
    assert finite_number(-0.5, 0.0, 1.0) is None


def test_span_text() -> None:
    assert span_text(0.0, 1.0) == "[0, 1]"
    assert span_text(0.0, 1.0, lo_open=True) == "(0, 1]"
    assert span_text(-math.inf, math.inf) == ""
