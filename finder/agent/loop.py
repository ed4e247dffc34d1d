"""The episode loop of every method, in the twin or on a robot: decision steps until the budget or the
agent's own stop. What happens after each step and to each target declared found is the caller's (the
twin's evaluator judges the claims; ``finder run`` reports them to the robot)."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

from finder.errors import FinderError
from finder.types import StopReason

if TYPE_CHECKING:
    from finder.agent.state import FoundTarget
    from finder.methods import AgentLike


def step_agent(
    agent: AgentLike, max_decision_steps: int, after_step: Callable[[], None],
    on_claim: Callable[[FoundTarget], None], out_of_time: Callable[[], bool] | None = None,
) -> tuple[StopReason, int]:
    """Decision steps to the budget or the agent's own stop, ``after_step`` after each, ``on_claim`` for each
    target it declares found. ``out_of_time``: a budget of time besides the steps' (a robot in real time,
    whose clock runs on while the method thinks), asked after each step. Returns the stop reason and the
    decision steps taken."""
    steps = 0
    while steps < max_decision_steps and not (steps and out_of_time is not None and out_of_time()):
        status = agent.step()
        steps += 1
        after_step()
        declared = {f.label: f for f in agent.found}
        for label in status.found_now:
            on_claim(declared[label])
        if status.done:
            if status.stop_reason is None:
                raise FinderError(f"{type(agent).__name__} stopped without a stop reason")
            return status.stop_reason, steps
    return StopReason.BUDGET, steps
