"""Loop rates that nest: a slower loop runs every N ticks of a faster one, N a whole number."""

from __future__ import annotations


def ticks_per(fast_hz: float, slow_hz: float) -> int | None:
    """How many ticks of the ``fast_hz`` loop one period of the ``slow_hz`` loop holds, or ``None`` when
    that is not a whole number >= 1 (to a relative 1e-6). The caller words the error: it knows the
    settings' names."""
    ratio = fast_hz / slow_hz
    n = round(ratio)
    return n if n >= 1 and abs(ratio - n) <= 1e-6 * max(1.0, ratio) else None
