"""The still-step breakdown of benchmarks/where_time_goes.py: each control tick counted by what the navigator did."""

from __future__ import annotations

from collections import Counter
from types import SimpleNamespace

from finder.planning.navigator import NavState, NavStatus
from finder.planning.recovery import RecoveryMode
from finder.types import STOP, VelocityCommand
from tests.benchmarks.benchmark_scripts import load_benchmark


def dwa(admissible: bool = True, held: tuple[float, float] | None = None) -> SimpleNamespace:
    return SimpleNamespace(admissible=admissible, held_by_unseen_xy_m=held)


class FakeNavigator:
    """Plays back (status, controller output or None) pairs, calling the controller as Navigator does."""

    def __init__(self, script: list[tuple[NavStatus, SimpleNamespace | None]]) -> None:
        self.script = list(script)
        self.controller = SimpleNamespace(compute=lambda out: out)

    def step(self) -> NavStatus:
        status, out = self.script.pop(0)
        if out is not None:
            self.controller.compute(out)
        return status


def test_each_tick_is_counted_by_what_the_navigator_did() -> None:
    wtg = load_benchmark("where_time_goes")
    active = NavState.ACTIVE
    script = [
        (NavStatus(STOP, NavState.IDLE), None),
        (NavStatus(STOP, active), None),  # waiting to (re)plan: the controller never ran
        (NavStatus(VelocityCommand(-0.1, 0.0), active, recovery=RecoveryMode.BACK_UP), dwa()),
        (NavStatus(STOP, active), dwa(admissible=False)),
        (NavStatus(STOP, active), dwa(held=(1.0, 2.0))),
        (NavStatus(STOP, active), dwa()),
        (NavStatus(VelocityCommand(0.05, 0.1), active), dwa()),  # under 0.1 m/s and 0.25 rad/s at 0.4 s
        (NavStatus(VelocityCommand(0.05, 0.3), active), dwa()),  # a real turn
        (NavStatus(VelocityCommand(0.2, 0.0), active), dwa()),
    ]
    ticks: Counter[str] = Counter()
    nav = FakeNavigator(script)
    wtg.watch_ticks(nav, ticks, 0.4)  # creeping: under 0.04 m and 0.1 rad in a 0.4 s decision step
    for _ in range(len(script)):
        nav.step()
    assert ticks == Counter({
        "no goal": 1, "no path": 1, "recovery back_up": 1, "controller braking": 1, "held by unseen": 1,
        "stop command": 1, "creeping command": 1, "commanded motion": 2,
    })
    ticks.clear()
    nav = FakeNavigator(script)
    wtg.watch_ticks(nav, ticks, 0.2)  # a 0.2 s step: under 0.2 m/s and 0.5 rad/s creeps, (0.05, 0.3) too
    for _ in range(len(script)):
        nav.step()
    assert ticks["creeping command"] == 2 and ticks["commanded motion"] == 1
