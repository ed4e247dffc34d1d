"""A dependency-free progress bar with ETA for batch runs, written to stderr.

On a terminal it redraws one line in place (``\\r``) at most every ``min_interval_s``; on a pipe or
file (CI logs) it prints a plain line only every ``log_every_fraction`` of the work, so logs stay short.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable
from typing import TextIO


def format_duration(seconds: float) -> str:
    """``75 -> '1:15'``, ``3725 -> '1:02:05'``; ``'?'`` when unknown."""
    if not math.isfinite(seconds) or seconds < 0:
        return "?"
    total = round(seconds)
    hours, rest = divmod(total, 3600)
    minutes, secs = divmod(rest, 60)
    return f"{hours}:{minutes:02d}:{secs:02d}" if hours else f"{minutes}:{secs:02d}"


class ProgressBar:
    """``update(failed=...)`` once per finished item; ``close()`` at the end. The clock is injectable for tests."""

    def __init__(
        self,
        total: int,
        *,
        stream: TextIO | None = None,
        label: str = "episodes",
        width: int = 30,
        min_interval_s: float = 0.2,
        log_every_fraction: float = 0.1,
        clock: Callable[[], float] = time.monotonic,
        enabled: bool = True,
    ) -> None:
        self.total = max(0, total)
        self.stream = stream if stream is not None else sys.stderr
        self.label = label
        self.width = width
        self.min_interval_s = min_interval_s
        self.log_every = max(1, math.ceil(self.total * log_every_fraction)) if self.total else 1
        self.clock = clock
        self.enabled = enabled
        self.done = 0
        self.failed = 0
        self._start = clock()
        self._last_draw = -math.inf
        isatty = getattr(self.stream, "isatty", None)
        self.tty = bool(isatty()) if callable(isatty) else False

    def eta_s(self) -> float:
        """Remaining seconds at the mean rate so far (inf before the first item)."""
        if self.done == 0:
            return math.inf
        elapsed = self.clock() - self._start
        return elapsed / self.done * (self.total - self.done)

    def line(self) -> str:
        frac = self.done / self.total if self.total else 1.0
        filled = round(frac * self.width)
        bar = "#" * filled + "-" * (self.width - filled)
        elapsed = self.clock() - self._start
        fail = f", {self.failed} failed" if self.failed else ""
        return (
            f"[{bar}] {self.done}/{self.total} {self.label} ({100 * frac:5.1f}%{fail}) "
            f"elapsed {format_duration(elapsed)} eta {format_duration(self.eta_s())}"
        )

    def update(self, n: int = 1, *, failed: int = 0) -> None:
        self.done += n
        self.failed += failed
        if not self.enabled:
            return
        now = self.clock()
        finished = self.done >= self.total
        if self.tty:
            if finished or now - self._last_draw >= self.min_interval_s:
                self.stream.write("\r" + self.line())
                self.stream.flush()
                self._last_draw = now
        elif finished or self.done % self.log_every == 0:
            self.stream.write(self.line() + "\n")
            self.stream.flush()

    def close(self) -> None:
        if self.enabled and self.tty:
            self.stream.write("\n")
            self.stream.flush()
