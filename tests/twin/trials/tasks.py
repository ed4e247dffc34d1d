"""Picklable task functions for the runner tests (spawned pool workers import this module)."""

from __future__ import annotations

import signal
import time

from twin.evaluation.row import EpisodeRow
from twin.trials.execution import TrialTask


def demo_run_fn(task: TrialTask) -> EpisodeRow:
    """Deterministic row from the seed; ``payload`` picks a misbehaviour: raise, sleep, hang (ignores SIGALRM)."""
    if task.payload == "raise":
        raise RuntimeError(f"boom in {task.episode_id}")
    if task.payload == "sleep":
        time.sleep(30.0)
    if task.payload == "hang":
        signal.signal(signal.SIGALRM, signal.SIG_IGN)
        time.sleep(30.0)
    success = task.seed % 2 == 0
    return EpisodeRow(
        episode_id=task.episode_id,
        method=task.method,
        success=success,
        progress=1.0 if success else 0.5,
        mspl=0.1 * (task.seed % 10) if success else 0.0,
        ppl=0.05 * (task.seed % 10),
        path_length_m=float(task.seed),
        optimal_length_m=float(task.seed) / 2,
        decision_steps=10 * task.seed,
        sim_time_s=float(task.seed),
        wall_time_s=0.0,
        error=None,
        num_targets=task.num_targets,
    )
