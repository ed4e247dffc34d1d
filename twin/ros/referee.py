"""The evaluator of a served episode: it stays on the twin's side of the door.

Each target a client declares found (``/finder/found``) is judged by the scene's
:class:`twin.evaluation.found.FoundJudge` at the TRUE pose at the claim's stamp (robot time, the
stamps of the twin's messages), as :func:`twin.episode.run.run_episode` judges its agent's claims.
A label's first claim is final (later ones are ignored); a label that is not one of the episode's
targets is a false claim. The status topic ends the episode when it says ``done``; its stop reason
and, when it reports them, the method's decision steps go to the row. A status that lists a label not
yet claimed waits for that claim (up to ``AWAIT_CLAIMS_S`` of wall time): over ROS 2 the found and
status topics keep no order between them, and the last claim may come after the end.
"""

from __future__ import annotations

import logging
import math
import time

from finder.ros.messages import FoundReport, StatusReport
from finder.types import Pose2D, StopReason
from twin.episode.evaluated_robot import EpisodeTruth
from twin.episode.run import EpisodeOutcome
from twin.episode.scene import EpisodeScene

LOG = logging.getLogger(__name__)
AWAIT_CLAIMS_S = 2.0


class Referee:
    """Judges claims and keeps what the row needs (see the module docstring)."""

    def __init__(self, scene: EpisodeScene, truth: EpisodeTruth) -> None:
        self._scene = scene
        self._truth = truth
        self._found: list[str] = []
        self._false: list[str] = []
        self._found_at: list[tuple[str, Pose2D]] = []
        self._stop_reason: StopReason | None = None
        self._decision_steps: int | None = None
        self._reported: frozenset[str] = frozenset()  # what the status says was declared found
        self._status_at = math.inf
        self.method: str | None = None  # the method the client says it ran

    @property
    def done(self) -> bool:
        """Whether the method said it has finished (and its claims came, or stopped being waited for)."""
        if self._stop_reason is None:
            return False
        return not self._awaited() or time.monotonic() - self._status_at >= AWAIT_CLAIMS_S

    def _awaited(self) -> set[str]:
        """Labels the status lists whose claims have not come."""
        return set(self._reported) - set(self._found) - set(self._false)

    @property
    def found(self) -> tuple[str, ...]:
        return tuple(self._found)

    def claim(self, report: FoundReport) -> bool | None:
        """Judge a claim: True found, False a false claim, None ignored (the label was claimed before)."""
        label = report.label
        if label in self._found or label in self._false:
            LOG.info("claim of %s at %.2f s ignored: %s was claimed before", label, report.stamp_s, label)
            return None
        pose = self._truth.true_pose_at(report.stamp_s)  # a finite stamp (the message reader checks)
        found = label in self._scene.targets and self._scene.judge.is_found(label, pose)
        (self._found if found else self._false).append(label)
        self._found_at.append((label, pose))
        LOG.info("claim of %s at %.2f s: %s (true pose %.2f, %.2f)", label, report.stamp_s,
                 "found" if found else "false claim", pose.x_m, pose.y_m)
        return found

    def status(self, report: StatusReport) -> None:
        if report.decision_steps is not None:
            self._decision_steps = report.decision_steps
        if report.method is not None:
            self.method = report.method
        if not report.done or self._stop_reason is not None:
            return
        self._reported = frozenset(report.found)
        self._status_at = time.monotonic()
        try:
            self._stop_reason = StopReason(report.stop_reason or "")
        except ValueError:
            self._stop_reason = StopReason.ALL_FOUND if self._all_found() else StopReason.NO_FRONTIER
            LOG.warning("status: stop reason %r is not one of %s; the row says %s", report.stop_reason,
                        ", ".join(r.value for r in StopReason), self._stop_reason.value)

    def outcome(self, elapsed_s: float, decision_hz: float, budget_steps: int) -> EpisodeOutcome:
        """The outcome after ``elapsed_s`` of simulated time: the method's stop reason, else the budget's;
        its reported decision steps, else the decisions that time held at ``decision_hz``."""
        steps = self._decision_steps
        if steps is None:
            steps = min(budget_steps, math.floor(elapsed_s * decision_hz + 1e-6))
        if self._stop_reason is not None and self._awaited():
            LOG.warning("the status lists %s, never claimed on the found topic", ", ".join(sorted(self._awaited())))
        reason = self._stop_reason or StopReason.BUDGET
        return EpisodeOutcome(tuple(self._found), tuple(self._false), tuple(self._found_at), reason, steps)

    def _all_found(self) -> bool:
        return set(self._scene.targets) <= set(self._found)
