"""The decision loop: the step budget, the agent's own stop, and a budget of time besides the steps'."""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

from finder.agent.loop import step_agent
from finder.types import StopReason


class _Agent:
    """Steps forever, claiming nothing (only what the loop reads of an agent)."""

    found: tuple[Any, ...] = ()

    def step(self) -> Any:
        return SimpleNamespace(found_now=(), done=False, stop_reason=None)


def agent() -> Any:
    return _Agent()


def test_the_step_budget_ends_the_loop() -> None:
    after: list[int] = []
    assert step_agent(agent(), 5, lambda: after.append(1), lambda claim: None) == (StopReason.BUDGET, 5)
    assert len(after) == 5


def test_a_clock_out_of_time_ends_it_first_but_never_before_one_step() -> None:
    asked: list[int] = []

    def out_of_time() -> bool:  # a robot clock that runs out after the third decision
        asked.append(1)
        return len(asked) >= 3

    assert step_agent(agent(), 100, lambda: None, lambda claim: None, out_of_time) == (StopReason.BUDGET, 3)
    assert step_agent(agent(), 100, lambda: None, lambda claim: None, lambda: True) == (StopReason.BUDGET, 1)
