"""One row per world for a method: success, found/K, path vs optimal, decisions, stop reason, plus the
odometry error (odometry vs true pose at the end and its maximum) and bumper-contact ticks.

Run: .venv/bin/python benchmarks/search_table.py finder 0,1,2,3,4,5,6,7,8,9,10,11
(seed 0, 3 targets, 500 decision steps, 320x240 Kinect: the search-loop acceptance setting)
"""

from __future__ import annotations

import sys
import time

from twin.config_files import override
from twin.episode.config import EpisodeConfig
from twin.episode.evaluated_robot import EvaluatedRobot
from twin.episode.run import run_episode


def main(method: str, worlds: list[int]) -> None:
    errors: list[float] = []
    contacts: list[int] = [0]
    wrapped = EvaluatedRobot.tick

    def tick(self: EvaluatedRobot) -> None:  # measure only: odometry vs truth after each tick
        wrapped(self)
        errors.append(self.odometry().pose.distance_to(self._truth.true_path[-1]))
        contacts[0] = int(self._robot.contact_ticks)

    EvaluatedRobot.tick = tick  # type: ignore[method-assign]
    print("world method success found/K path_m optimal_m decisions stop odom_err_end/max_m contact_ticks wall_s")
    for ws in worlds:
        errors.clear()
        contacts[0] = 0
        cfg = override(EpisodeConfig(), {"world.seed": ws, "method.name": method})  # a 320x240 Kinect
        t0 = time.time()
        r = run_episode(cfg)
        opt = f"{r.optimal_length_m:.1f}"
        err = f"{errors[-1]:.2f}/{max(errors):.2f}" if errors else "-"
        print(ws, method, r.success, f"{len(r.found)}/{len(r.targets)}", f"{r.path_length_m:.1f}", opt,
              r.decision_steps, r.stop_reason, err, contacts[0], f"{time.time() - t0:.0f}", flush=True)


if __name__ == "__main__":
    main(sys.argv[1], [int(x) for x in sys.argv[2].split(",")])
