"""The referee of a served episode: a status that lists a claim still on its way waits for it."""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

import pytest

from finder.ros.messages import FoundReport, StatusReport
from finder.types import Pose2D
from twin.ros import referee as referee_module
from twin.ros.referee import Referee


def make_referee() -> Referee:
    scene: Any = SimpleNamespace(targets=("tv", "sofa"), judge=SimpleNamespace(is_found=lambda label, pose: True))
    truth: Any = SimpleNamespace(true_pose_at=lambda stamp_s: Pose2D(1.0, 2.0, 0.0))
    return Referee(scene, truth)


def test_the_status_waits_for_the_claim_it_lists() -> None:
    referee = make_referee()
    referee.claim(FoundReport("tv", 1.0, Pose2D(0.0, 0.0, 0.0)))
    referee.status(StatusReport(True, "budget", ("tv", "sofa")))  # sofa's claim is still on its way
    assert not referee.done
    referee.claim(FoundReport("sofa", 2.0, Pose2D(0.0, 0.0, 0.0)))
    assert referee.done and referee.found == ("tv", "sofa")


def test_a_claim_that_never_comes_is_waited_for_a_while(monkeypatch: pytest.MonkeyPatch) -> None:
    now = [100.0]
    monkeypatch.setattr(referee_module.time, "monotonic", lambda: now[0])
    referee = make_referee()
    referee.status(StatusReport(True, "budget", ("sofa",)))
    assert not referee.done
    now[0] += referee_module.AWAIT_CLAIMS_S
    assert referee.done and referee.found == ()  # judged on what came: sofa was never claimed
