"""Real-time pacing of the served twin: one control period of simulated time per period of wall time
(divided by the real-time factor), sleeping when ahead; when rendering cannot keep up it says so once.
"""

from __future__ import annotations

import logging
import threading
import time

LOG = logging.getLogger(__name__)
MAX_DEBT_S = 1.0  # further behind than this, the schedule restarts from now (no sprint to catch up)
CHECK_AFTER_S = 2.0  # wall time before the achieved rate is judged


class Pacer:
    """Sleeps to keep simulated time in step with wall time; warns once when it falls behind."""

    def __init__(self, control_period_s: float, real_time_factor: float, lag_ratio: float = 0.9,
                 check_after_s: float = CHECK_AFTER_S) -> None:
        self._check_after_s = check_after_s
        self._period_wall_s = control_period_s / real_time_factor
        self._control_period_s = control_period_s
        self._factor = real_time_factor
        self._lag_ratio = lag_ratio
        self._start_s = self._next_s = time.perf_counter()
        self._ticks = self._frames = 0
        self.warned = False

    def tick_done(self, rendered: bool, stop: threading.Event) -> None:
        """After one control tick: sleep until the next one is due (or ``stop`` is set)."""
        self._ticks += 1
        self._frames += int(rendered)
        self._next_s += self._period_wall_s
        now = time.perf_counter()
        if self._next_s > now:
            stop.wait(self._next_s - now)
        elif now - self._next_s > MAX_DEBT_S:
            self._next_s = now
        self._check(now)

    def achieved(self, now_s: float | None = None) -> tuple[float, float]:
        """(real-time factor achieved, frames rendered per wall second) since the start."""
        wall_s = max((time.perf_counter() if now_s is None else now_s) - self._start_s, 1e-9)
        return self._ticks * self._control_period_s / wall_s, self._frames / wall_s

    def _check(self, now_s: float) -> None:
        if self.warned or now_s - self._start_s < self._check_after_s:
            return
        factor, fps = self.achieved(now_s)
        if factor < self._lag_ratio * self._factor:
            self.warned = True
            LOG.warning("the twin cannot keep up with real time: it runs at %.2fx (asked %.2fx), %.1f frames/s "
                        "rendered; lower --camera-hz or the Kinect's resolution, or serve --lockstep",
                        factor, self._factor, fps)
