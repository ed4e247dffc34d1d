"""The one check of a number read from a user's input (a world file, a ROS map, a message, a results row).

Every reader of input fields asks :func:`finite_number` and words its own error around the answer, so
the rule is written once: an ``int`` or ``float`` (a JSON ``true`` is not a number), finite (an integer
too large for a float counts as infinite), within ``[lo, hi]`` (``(lo, hi]`` with ``lo_open``).
"""

from __future__ import annotations

import math
from typing import Any


def finite_number(value: Any, lo: float = -math.inf, hi: float = math.inf, lo_open: bool = False) -> float | None:
    """``value`` as a float when it is a finite number within the bounds, else None."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        return None
    try:
        number = float(value)
    except OverflowError:  # an integer beyond a float
        return None
    if not math.isfinite(number) or number > hi or (number <= lo if lo_open else number < lo):
        return None
    return number


def span_text(lo: float, hi: float, lo_open: bool = False) -> str:
    """How a message writes the bounds: ``[0, 1]``, ``(0, 1]``; empty for an unbounded number."""
    if lo == -math.inf and hi == math.inf:
        return ""
    return f"{'(' if lo_open else '['}{lo:g}, {hi:g}]"
